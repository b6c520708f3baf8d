#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Turn bench/out/core_bench.csv (+ .json metadata) into docs/RESULTS.md.

    python3 bench/make_results.py [--csv bench/out/core_bench.csv]
                                  [--json bench/out/core_bench.json]
                                  [--out docs/RESULTS.md]

Python 3 standard library only. Distances are shown as % of the input's
bounding-box diagonal with the absolute value in parentheses; the best value
of each column (among the runs that were measured) is in bold.
"""
import argparse
import csv
import json
import os
import sys

BENCH = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(BENCH)
OURS_PREFIX = "meshsimp-"
# a peer whose vertex count misses the target by more than this is flagged
ON_TARGET_PCT = 2.0

COLS = [  # (key, header, kind)
    ("seconds", "time s", "plain"),
    ("rss_kb", "RSS MB", "rss"),
    ("out_vertices", "V", "count"),
    ("out_faces", "F", "count"),
    ("fwd_max", "fwd max", "dist"),
    ("fwd_mean", "fwd mean", "dist"),
    ("fwd_rms", "fwd rms", "dist"),
    ("bwd_max", "bwd max", "dist"),
    ("bwd_mean", "bwd mean", "dist"),
    ("bwd_rms", "bwd rms", "dist"),
    ("rms", "**RMS** (2-sided)", "dist"),
    ("hausdorff", "**Hausdorff**", "dist"),
]

TOOL_DESC = {
    "meshsimp-qem": "meshsimp `--metric qem`",
    "meshsimp-amqe": "meshsimp `--metric amqe`",
    "meshsimp-smqe": "meshsimp `--metric smqe`",
    "meshopt": "meshoptimizer `meshopt_simplify` (options 0, index target searched to hit the vertex count)",
    "cgal-gh": "CGAL `edge_collapse` + `GarlandHeckbert_plane_policies`",
    "cgal-lt": "CGAL `edge_collapse` + `LindstromTurk_cost`/`LindstromTurk_placement`",
    "openmesh": "OpenMesh `DecimaterT` + `ModQuadricT` (priority) + `ModNormalFlippingT`, `decimate_to`",
    "meshlab": "MeshLab 2020.09 Quadric Edge Collapse Decimation (`bench/meshlab_qec.mlx`)",
}


def fnum(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def fmt_abs(x):
    return "%.3g" % x


def cell(row, key, kind):
    v = fnum(row.get(key))
    if v is None:
        return "–"
    if kind == "rss":
        return "%.0f" % (v / 1024.0)
    if kind == "count":
        return "%d" % v
    if kind == "plain":
        return "%.2f" % v if v < 100 else "%.0f" % v
    diag = fnum(row.get("bbox_diagonal"))
    if diag:
        return "%.4f%% (%s)" % (100.0 * v / diag, fmt_abs(v))
    return fmt_abs(v)


def is_ours(tool):
    return tool.startswith(OURS_PREFIX)


def measured(r):
    return r.get("status") == "ok"


def on_target(r):
    ve = fnum(r.get("vertex_error_pct"))
    return ve is not None and abs(ve) <= ON_TARGET_PCT


def table(rows):
    out = []
    hdr = ["tool"] + [h for _, h, _ in COLS] + ["status"]
    out.append("| " + " | ".join(hdr) + " |")
    out.append("|" + "|".join(["---"] + ["---:"] * len(COLS) + ["---"]) + "|")
    best = {}
    for key, _, kind in COLS:
        if kind == "count":
            continue
        vals = [fnum(r.get(key)) for r in rows if measured(r) or (kind in ("plain", "rss") and fnum(r.get(key)) is not None)]
        vals = [v for v in vals if v is not None]
        if vals:
            best[key] = min(vals)
    for r in rows:
        cells = [r["tool"]]
        for key, _, kind in COLS:
            c = cell(r, key, kind)
            v = fnum(r.get(key))
            if key in best and v is not None and v == best[key] and (measured(r) or kind in ("plain", "rss")):
                c = "**%s**" % c
            if key == "out_vertices" and v is not None and not on_target(r):
                c += " †"
            cells.append(c)
        st = r.get("status", "")
        note = r.get("note", "")
        cells.append(st + (" (%s)" % note.replace("|", "/") if note and st != "ok" else ""))
        out.append("| " + " | ".join(cells) + " |")
    return out


def wins(rows, ours_pick, key, flt):
    """Does min over ours_pick beat min over the peers on key (both sides
    restricted to rows passing flt)?
    Returns (True/False/None, our value, best peer value, best peer)."""
    ours = [fnum(r.get(key)) for r in rows if r["tool"] in ours_pick and measured(r) and flt(r)]
    ours = [v for v in ours if v is not None]
    peers = [(fnum(r.get(key)), r["tool"]) for r in rows
             if not is_ours(r["tool"]) and measured(r) and flt(r)]
    peers = [p for p in peers if p[0] is not None]
    if not ours or not peers:
        return None, None, None, None
    o = min(ours)
    p = min(peers)
    return o < p[0], o, p[0], p[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--csv", default=os.path.join(BENCH, "out", "core_bench.csv"))
    ap.add_argument("--json", default=os.path.join(BENCH, "out", "core_bench.json"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "RESULTS.md"))
    a = ap.parse_args()
    if not os.path.exists(a.csv):
        print("make_results: %s not found; run bench/core_bench.sh first" % a.csv, file=sys.stderr)
        return 1
    with open(a.csv, newline="") as f:
        rows = list(csv.DictReader(f))
    meta = {}
    if os.path.exists(a.json):
        try:
            with open(a.json) as f:
                meta = json.load(f).get("machine", {})
        except ValueError:
            meta = {}

    meshes, targets = [], {}
    for r in rows:
        if r["mesh"] not in meshes:
            meshes.append(r["mesh"])
        targets.setdefault(r["mesh"], [])
        if r["target_pct"] not in targets[r["mesh"]]:
            targets[r["mesh"]].append(r["target_pct"])
    tools = []
    for r in rows:
        if r["tool"] not in tools:
            tools.append(r["tool"])
    ours_tools = [t for t in tools if is_ours(t)]

    L = []
    L.append("# Core engine benchmark results")
    L.append("")
    L.append("Generated by `bench/make_results.py` from `bench/out/core_bench.csv`; do not edit by hand.")
    L.append("")
    L.append("**The current engine** (the `--qem-until` schedule and the `--fit` pass, issue 14) against CGAL and "
             "meshoptimizer on every shared scan, CAD and island mesh, with the previous default (plain `smqe`) in the "
             "same table: [RESULTS-engine.md](RESULTS-engine.md) (`python3 bench/engine_bench.py`). The tables below "
             "are the earlier core benchmark, kept as the previous numbers.")
    L.append("")
    L.append("Out-of-core pipeline (memory, speed, quality vs in core): [RESULTS-pipeline.md](RESULTS-pipeline.md).")
    L.append("")
    L.append("Error curves over 50%–0.5% on every shared scan and CAD mesh, renders and the thesis's"
             " chapter 5 experiments: [COMPARE.md](COMPARE.md) (`bench/compare`).")
    L.append("")
    L.append("## Machine and run")
    L.append("")
    L.append("- date: %s" % meta.get("date", "?"))
    L.append("- machine: %s cores (`nproc`), %s, %s memory; %s, %s" % (
        meta.get("nproc", "?"), meta.get("cpu", "?"), meta.get("memory", "?"),
        meta.get("os", "?"), meta.get("kernel", "?")))
    L.append("- meshsimp: `%s` (%s, built %s, sha256 %s); tree at commit %s%s; threads: %s" % (
        meta.get("meshsimp", "?"), meta.get("meshsimp_version", "") or "?", meta.get("meshsimp_mtime", "?"),
        (meta.get("meshsimp_sha256") or "?")[:12], meta.get("git_commit", "?"),
        " (with uncommitted changes)" if meta.get("git_dirty") else "", meta.get("threads", "?")))
    if meta.get("loadavg_at_start"):
        L.append("- load average when the run started: %s (on an idle machine it is near 0; higher values inflate the times)"
                 % meta["loadavg_at_start"])
    pv = meta.get("peer_versions", {})
    if pv:
        L.append("- peers (Debian packages): " + ", ".join("%s %s" % (k, v or "?") for k, v in sorted(pv.items())))
    L.append("- rerun: `%s && python3 bench/make_results.py`" % meta.get("command", "bench/core_bench.sh"))
    mc = (meta.get("measure_command") or "meshsimp measure").split()
    measure_cmd = " ".join([os.path.basename(mc[0]).split("-")[0]] + mc[1:]) if mc else "meshsimp measure"
    L.append("")
    L.append("## How it is measured")
    L.append("")
    L.append("- Targets are % of the input file's vertex count; every tool is asked for that vertex count.")
    L.append("- time = wall seconds and RSS = peak resident set of the tool's process (`/usr/bin/time -f '%e %M'`),"
             " file I/O included. meshsimp runs with its default thread count unless stated above; the peers are"
             " single-threaded. MeshLab takes a face target: `bench/peers/peer_meshlab.sh` corrects it by"
             " 2×(target−V) and reruns until V is within 0.5%; only the kept meshlabserver run is timed (Xvfb"
             " excluded). meshoptimizer takes an index-count target: `peer_meshopt` searches it in-process, and"
             " that search is inside its time.")
    L.append("- V, F = referenced vertices and triangles of the written file (counted by `peer_info`)."
             " † = more than %.0f%% off the target vertex count (the tool stopped early: it could not"
             " collapse further on that input)." % ON_TARGET_PCT)
    L.append("- Distances: `%s ORIGINAL OUTPUT --json` against the original input file:"
             " fwd = input→output, bwd = output→input; RMS and Hausdorff are the two-sided values it reports"
             " (the larger of the two directions);"
             " shown as %% of the input's bounding-box diagonal, absolute value in parentheses. Lower is better;"
             " the best of each column is bold." % measure_cmd)
    L.append("")
    L.append("Tools:")
    L.append("")
    for t in tools:
        L.append("- `%s`: %s" % (t, TOOL_DESC.get(t, t)))
    L.append("")

    # ---------------------------------------------------------------- summary
    L.append("## Summary")
    L.append("")
    sum_targets = ["2", "1"]
    picks = [("best of ours", ours_tools)] + [(t, [t]) for t in ours_tools]
    any_summary = False
    for key, label in (("rms", "two-sided RMS"), ("hausdorff", "Hausdorff")):
        L.append("### %s: meshes where meshsimp beats every peer" % label)
        L.append("")
        L.append("| meshsimp | " + " | ".join(
            "%s%%, all runs | %s%%, on-target runs only" % (t, t) for t in sum_targets) + " |")
        L.append("|---|" + "---:|" * (2 * len(sum_targets)))
        for name, pick in picks:
            cells = []
            for t in sum_targets:
                for flt in (lambda r: True, on_target):
                    won = total = 0
                    for m in meshes:
                        rs = [r for r in rows if r["mesh"] == m and r["target_pct"] == t]
                        w, _, _, _ = wins(rs, pick, key, flt)
                        if w is None:
                            continue
                        total += 1
                        won += 1 if w else 0
                    cells.append("%d / %d" % (won, total) if total else "–")
                    any_summary = any_summary or total > 0
            L.append("| %s | %s |" % (name, " | ".join(cells)))
        L.append("")
    L.append("\"all runs\" compares every measured run; \"on-target runs only\" leaves out, on both sides,"
             " runs more than %.0f%% off the target vertex count (a run that stopped with more vertices has an"
             " easier job). A mesh counts when both sides have a run." % ON_TARGET_PCT)
    L.append("")
    if not any_summary:
        L.append("(no target of 2% or 1% with both a measured meshsimp run and a measured peer run)")
        L.append("")
    # per-mesh detail of the best-of-ours comparison
    L.append("Per mesh, all runs (best of ours vs best peer, two-sided RMS and Hausdorff in %% of the bbox"
             " diagonal; † = that run is more than %.0f%% off the target vertex count):" % ON_TARGET_PCT)
    L.append("")
    L.append("| mesh | target | ours RMS | best peer RMS | ours Hausdorff | best peer Hausdorff |")
    L.append("|---|---:|---:|---:|---:|---:|")
    for m in meshes:
        for t in targets[m]:
            rs = [r for r in rows if r["mesh"] == m and r["target_pct"] == t]
            diag = None
            for r in rs:
                diag = diag or fnum(r.get("bbox_diagonal"))
            cells = []
            for key in ("rms", "hausdorff"):
                w, o, p, pt = wins(rs, ours_tools, key, lambda r: True)
                if w is None:
                    cells += ["–", "–"]
                    continue
                sc = (100.0 / diag) if diag else 1.0
                ot = next((r["tool"] for r in rs if is_ours(r["tool"]) and measured(r) and fnum(r.get(key)) == o), "")
                orow = next((r for r in rs if r["tool"] == ot), {})
                prow = next((r for r in rs if r["tool"] == pt), {})
                oc = "%.4f%% (%s%s)" % (o * sc, ot.replace(OURS_PREFIX, ""), "" if on_target(orow) else " †")
                pc = "%.4f%% (%s%s)" % (p * sc, pt, "" if on_target(prow) else " †")
                if w:
                    oc = "**%s**" % oc
                else:
                    pc = "**%s**" % pc
                cells += [oc, pc]
            L.append("| %s | %s%% | %s |" % (m, t, " | ".join(cells)))
    L.append("")

    # ------------------------------------------- speed (bench/speed_bench.sh)
    speed = os.path.join(BENCH, "out", "speed.md")
    if os.path.exists(speed):
        with open(speed) as f:
            L.extend(f.read().rstrip().split("\n"))
        L.append("")

    # ------------------------- robustness counts (docs/robustness-summary.md)
    summary = os.path.join(ROOT, "docs", "robustness-summary.md")
    if os.path.exists(summary):
        with open(summary) as f:
            L.extend(f.read().rstrip().split("\n"))
        L.append("")

    # ----------------------------------------------------------------- tables
    L.append("## Per mesh and target")
    L.append("")
    for m in meshes:
        first = next(r for r in rows if r["mesh"] == m)
        diag = None
        for r in rows:
            if r["mesh"] == m:
                diag = diag or fnum(r.get("bbox_diagonal"))
        L.append("### %s (`%s`, %s vertices, %s faces%s)" % (
            m, first.get("input", ""), first.get("input_vertices", "?"), first.get("input_faces", "?"),
            ", bbox diagonal %.6g" % diag if diag else ""))
        L.append("")
        for t in targets[m]:
            rs = [r for r in rows if r["mesh"] == m and r["target_pct"] == t]
            L.append("#### %s%% → %s vertices" % (t, rs[0].get("target_vertices", "?")))
            L.append("")
            L.extend(table(rs))
            L.append("")
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        f.write("\n".join(L).rstrip() + "\n")
    print("wrote %s (%d runs)" % (a.out, len(rows)), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
