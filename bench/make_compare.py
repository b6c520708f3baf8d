#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""bench/out/compare/{sweep,thesis}.csv (+ .json, thesis_info.json, renders)
-> docs/COMPARE.md and the error-curve PNGs in docs/img/compare/.
Called by bench/compare (step `report`); needs Debian's python3-matplotlib.

    /usr/bin/python3 bench/make_compare.py [--dir bench/out/compare] [--img docs/img/compare]
                                           [--out docs/COMPARE.md]
"""
import argparse
import csv
import json
import os
import statistics
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

BENCH = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(BENCH)
sys.path.insert(0, BENCH)
from make_results import TOOL_DESC, fnum, is_ours, measured, on_target, table, ON_TARGET_PCT  # noqa: E402
import compare  # noqa: E402

STYLE = {  # tool: (colour, marker, line)
    "meshsimp-qem": ("#9ecae1", "o", "-"), "meshsimp-amqe": ("#3182bd", "s", "-"),
    "meshsimp-smqe": ("#08306b", "D", "-"), "meshopt": ("#e6550d", "v", "--"),
    "cgal-gh": ("#31a354", "^", "--"), "cgal-lt": ("#a1d99b", "<", "--"),
    "openmesh": ("#756bb1", ">", "--"), "meshlab": ("#d62728", "x", "--"),
}
# Numbers the thesis's chapter 5 text gives (Metro Hausdorff; "QE" = its quadratic error, eq. 3.3)
THESIS_NUMBERS = [
    ("horse", "411v", "Hausdorff", {"meshsimp-smqe": 0.003569, "meshsimp-amqe": 0.0077, "meshsimp-qem": 0.0080},
     "text after Fig. 5.11 (the 411-vertex horse)"),
    ("horse", "411v", "quadratic_error",
     {"meshsimp-amqe": 2.2907e-7, "meshsimp-smqe": 2.3243e-7, "meshsimp-qem": 2.7302e-7}, "same paragraph"),
    ("beethoven", "405v", "Hausdorff", {"meshsimp-smqe": 0.24415, "meshsimp-amqe": 1.510782},
     "text by Fig. 5.25; the thesis's Beethoven has 2,655 vertices, ours 2,521"),
    ("beethoven", "1405v", "Hausdorff",
     {"meshsimp-smqe": 0.200734, "meshsimp-amqe": 0.432407}, "same paragraph"),
]


def load(path):
    if not os.path.exists(path):
        return [], {}
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    meta = {}
    js = os.path.splitext(path)[0] + ".json"
    if os.path.exists(js):
        try:
            with open(js) as f:
                meta = json.load(f).get("machine", {})
        except ValueError:
            pass
    return rows, meta


def pct(r, key):
    v, d = fnum(r.get(key)), fnum(r.get("bbox_diagonal"))
    return 100.0 * v / d if v is not None and d else None


def order(items, ref):
    return sorted(items, key=lambda x: ref.index(x) if x in ref else 99)


def plot_mesh(mesh, rows, tools, path):
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), dpi=100)
    for ax, key, label in ((axes[0], "rms", "two-sided RMS"), (axes[1], "hausdorff", "Hausdorff")):
        for t in tools:
            pts = sorted((int(r["out_vertices"]), pct(r, key)) for r in rows
                         if r["tool"] == t and measured(r) and pct(r, key))
            if not pts:
                continue
            c, m, ls = STYLE.get(t, ("k", ".", ":"))
            ax.plot([p[0] for p in pts], [p[1] for p in pts], ls, color=c, marker=m, ms=3.5, lw=1.2,
                    label=t.replace("meshsimp-", "ours "))
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("vertices of the result")
        ax.set_ylabel("%s, %% of bbox diagonal" % label)
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
        ax.set_title("%s: %s" % (mesh, label), fontsize=10)
    h, lab = axes[0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=len(lab), fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(path + ".tmp.png")
    plt.close(fig)
    from PIL import Image  # a palette PNG is a third of the size
    Image.open(path + ".tmp.png").convert("RGB").quantize(colors=128).save(path + ".tmp2.png", optimize=True)
    os.remove(path + ".tmp.png")
    os.replace(path + ".tmp2.png", path)


def complete(rows, m, p):
    """The runs of mesh m at target p when every tool that ran was measured on target, else []."""
    rs = [r for r in rows if r["mesh"] == m and r["target_pct"] == p and r["status"] != "skipped"]
    if len(rs) < 2 or not all(measured(r) and on_target(r) and fnum(r.get("rms")) is not None
                              and fnum(r.get("hausdorff")) is not None for r in rs):
        return []
    return rs


def machine_lines(meta, rows, what):
    L = ["- %s: %s; %s cores (`nproc`), %s, %s memory; %s" % (
        what, meta.get("date", "?"), meta.get("nproc", "?"), meta.get("cpu", "?"), meta.get("memory", "?"),
        meta.get("os", "?"))]
    L.append("- meshsimp: `%s` (sha256 %s), tree at commit %s%s; threads: %s" % (
        meta.get("meshsimp_version", "") or "?", (meta.get("meshsimp_sha256") or "?")[:12],
        meta.get("git_commit", "?"), " (with uncommitted changes)" if meta.get("git_dirty") else "",
        meta.get("threads", "?")))
    loads = [fnum(r.get("load1")) for r in rows if fnum(r.get("load1")) is not None]
    if loads:
        L.append("- load average (1 min, `/proc/loadavg`) at the start of each run: min %.2f, median %.2f, max %.2f"
                 " (%d runs; the machine has %s cores shared with other work, so times above ~1 s are inflated"
                 " when the load exceeds the core count; distances are not affected)"
                 % (min(loads), statistics.median(loads), max(loads), len(loads), meta.get("nproc", "?")))
    pv = meta.get("peer_versions", {})
    if pv:
        L.append("- peers (Debian packages): " + ", ".join("%s %s" % (k, v or "?") for k, v in sorted(pv.items())))
    return L


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir", default=os.path.join(BENCH, "out", "compare"))
    ap.add_argument("--img", default=os.path.join(ROOT, "docs", "img", "compare"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "COMPARE.md"))
    ap.add_argument("--meshes-dir", default="")
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    rows, meta = load(os.path.join(a.dir, "sweep.csv"))
    trows, tmeta = load(os.path.join(a.dir, "thesis.csv"))
    if not rows and not trows:
        print("make_compare: no results in %s; run bench/compare first" % a.dir, file=sys.stderr)
        return 1
    os.makedirs(a.img, exist_ok=True)
    md_dir = os.path.dirname(os.path.abspath(a.out))
    rel_img = os.path.relpath(a.img, md_dir)
    tools = order(list(dict.fromkeys(r["tool"] for r in rows + trows)), list(STYLE))
    meshes = list(dict.fromkeys(r["mesh"] for r in rows))
    targets = list(dict.fromkeys(r["target_pct"] for r in rows))

    L = ["# Comparison with the peers: error curves, renders, thesis experiments", ""]
    L.append("Generated by `bench/make_compare.py` from `bench/out/compare/` (run `bench/compare`);"
             " do not edit by hand. The core benchmark's tables are in [RESULTS.md](RESULTS.md).")
    L.append("")
    if a.quick:
        L += ["**Quick run (`bench/compare --quick`): a subset only.**", ""]
    findings = os.path.join(BENCH, "compare_findings.md")
    if os.path.exists(findings) and not a.quick:
        # hand-written reading of a full run (bench/compare_findings.md); it names the run it reads
        with open(findings) as f:
            L += f.read().rstrip().split("\n") + [""]
    L += ["## Machine and run", ""]
    if meta:
        L += machine_lines(meta, rows, "sweep")
    if tmeta:
        L += machine_lines(tmeta, trows, "thesis runs")[:1] + machine_lines(tmeta, trows, "thesis runs")[2:3]
    L.append("- rerun: `bench/compare` (all, under an hour), `bench/compare --quick` (minutes),"
             " `bench/compare --steps report` (this page from the CSVs)")
    L.append("- results: `bench/out/compare/sweep.csv`, `thesis.csv` (one row per run, the columns of"
             " `bench/core_bench.py`), `sweep.json`/`thesis.json` (plus the raw `measure --json` and meshsimp"
             " reports), `thesis_info.json` (`meshsimp info --json` of every thesis output); not committed")
    L.append("")
    L += ["## How it is measured", ""]
    L.append("Each run is `bench/core_bench.py`'s (see [RESULTS.md](RESULTS.md#how-it-is-measured) and"
             " [bench/README.md](../bench/README.md)): every tool is asked for round(p × V) vertices; wall time"
             " and peak RSS from `/usr/bin/time -f '%e %M'` (file I/O included; meshsimp uses both cores, the"
             " peers one); the written file is measured two-sided against the original with"
             " `meshsimp measure ORIGINAL OUT --json` (Metro-style sampling, exact closest points)."
             " Distances are % of the input's bounding-box diagonal. Lower is better.")
    L.append("")
    L.append("Sweep: the meshes of `scans/` and `cad/` in `../shared/meshes/MANIFEST.tsv` at %s%% of their"
             " vertices; targets below %d vertices are skipped (status `skipped`)." % (
                 "%, ".join(compare.SWEEP), compare.MIN_TARGET))
    L.append("Left out of the sweep:")
    L.append("")
    for rel, why in compare.SKIP.items():
        L.append("- `%s`: %s" % (rel, why))
    L.append("")
    L.append("Tools:")
    L.append("")
    for t in tools:
        L.append("- `%s`: %s" % (t, TOOL_DESC.get(t, t)))
    L.append("")

    # ------------------------------------------------------------ summary
    if rows:
        L += ["## Summary", ""]
        L.append("How far each tool is from the best tool on the same mesh and target: the median over the"
                 " meshes of (tool's value / best value of all tools), so 1.00 = always the best; n = meshes."
                 " A mesh and target count only when *every* tool was measured within %.0f%% of the target"
                 " vertex count: a tool that stopped early has an easier job, and a comparison among the few"
                 " tools that did not stop says little. The cases left out are listed below the tables."
                 % ON_TARGET_PCT)
        L.append("")
        for key, label in (("rms", "two-sided RMS"), ("hausdorff", "Hausdorff")):
            L.append("### %s, median ratio to the best" % label)
            L.append("")
            L.append("| tool | " + " | ".join("%s%%" % t for t in targets) + " |")
            L.append("|---|" + "---:|" * len(targets))
            ratios = {t: {p: [] for p in targets} for t in tools}
            for m in meshes:
                for p in targets:
                    rs = complete(rows, m, p)
                    if not rs:
                        continue
                    best = min(fnum(r[key]) for r in rs)
                    for r in rs:
                        ratios[r["tool"]][p].append(fnum(r[key]) / best if best > 0 else 1.0)
            for t in tools:
                cells = []
                for p in targets:
                    v = ratios[t][p]
                    cells.append("%.2f (n=%d)" % (statistics.median(v), len(v)) if v else "–")
                best_row = min((statistics.median(ratios[x][p]) for x in tools if ratios[x][p]), default=None)
                L.append("| %s | %s |" % (t, " | ".join(cells)))
            L.append("")
        L.append("### wins: mesh × target cases where the tool has the lowest value (same cases)")
        L.append("")
        L.append("| tool | RMS wins | Hausdorff wins | of |")
        L.append("|---|---:|---:|---:|")
        cnt = {t: [0, 0] for t in tools}
        cases = 0
        for m in meshes:
            for p in targets:
                rs = complete(rows, m, p)
                if not rs:
                    continue
                cases += 1
                for i, key in enumerate(("rms", "hausdorff")):
                    best = min(rs, key=lambda r: fnum(r[key]))
                    cnt[best["tool"]][i] += 1
        for t in tools:
            L.append("| %s | %d | %d | %d |" % (t, cnt[t][0], cnt[t][1], cases))
        L.append("")
        L.append("### time and peak memory, median over meshes")
        L.append("")
        L.append("Wall seconds of the tool's process over every measured run at that target (all meshes, also"
                 " the ones where a tool stopped early), under the load given above.")
        L.append("")
        L.append("| tool | " + " | ".join("%s%% s" % t for t in targets) + " | median peak RSS MB |")
        L.append("|---|" + "---:|" * (len(targets) + 1))
        for t in tools:
            cells = []
            for p in targets:
                v = [fnum(r["seconds"]) for r in rows if r["tool"] == t and r["target_pct"] == p and measured(r)]
                cells.append("%.2f" % statistics.median(v) if v else "–")
            rss = [fnum(r["rss_kb"]) for r in rows if r["tool"] == t and measured(r) and fnum(r.get("rss_kb"))]
            cells.append("%.0f" % (statistics.median(rss) / 1024) if rss else "–")
            L.append("| %s | %s |" % (t, " | ".join(cells)))
        L.append("")
        bad = [r for r in rows if r["status"] not in ("ok", "skipped")]
        off = [r for r in rows if measured(r) and not on_target(r)]
        L.append("Runs that failed or could not be measured: %d%s." % (len(bad), "" if not bad else ": " + "; ".join(
            "%s %s%% %s (%s: %s)" % (r["mesh"], r["target_pct"], r["tool"], r["status"], r["note"][:80]) for r in bad)))
        L.append("Measured runs more than %.0f%% off the target vertex count (their mesh × target is left out"
                 " above; shown in the plots and marked † in the tables): %d. They are runs where the tool stopped early (no valid"
                 " collapse left: boundaries, non-manifold input, or its own safeguards). Fewest vertices each"
                 " tool reached on the meshes where some tool stopped early:" % (ON_TARGET_PCT, len(off)))
        L.append("")
        stuck = list(dict.fromkeys(r["mesh"] for r in off))
        if stuck:
            L.append("| mesh | smallest target | " + " | ".join(tools) + " |")
            L.append("|---|---:|" + "---:|" * len(tools))
            for m in stuck:
                mr = [r for r in rows if r["mesh"] == m and measured(r)]
                cells = []
                for t in tools:
                    vs = [int(r["out_vertices"]) for r in mr if r["tool"] == t]
                    cells.append("%d" % min(vs) if vs else "–")
                tmin = min(int(r["target_vertices"]) for r in mr)
                L.append("| %s | %d | %s |" % (m, tmin, " | ".join(cells)))
        L.append("")

    # ------------------------------------------------------------ renders
    scales = {}
    sp = os.path.join(a.img, "render_scales.json")
    if os.path.exists(sp):
        with open(sp) as f:
            scales = json.load(f)
    if scales:
        L += ["## Renders", ""]
        L.append("Top row: the original and each tool's result, flat-shaded (facets show the triangles the tool"
                 " kept), boundary edges (edges of one triangle) in red. Bottom row: the *original* surface coloured by each original vertex's distance to that"
                 " result (`meshsimp measure RESULT ORIGINAL --colored`), on one colour scale per mesh (0 to the"
                 " largest 99th percentile of the tools; redder is worse); the caption gives the two-sided RMS"
                 " and Hausdorff in % of the bbox diagonal. Colouring the original rather than the result shows"
                 " the error between the result's vertices, which lie on or near the surface by construction."
                 " Rendered with VTK 9.1 (Debian `python3-vtk9`, Mesa under Xvfb) by `bench/render.py`.")
        L.append("")
        for mesh, s in scales.items():
            what = ("%s vertices" % s["pct"][:-1]) if s["pct"].endswith("v") else ("%s%%" % s["pct"])
            below = s.get("elev", 0) < 0
            L.append("### %s at %s%s" % (mesh, what, ", seen from below (the base and its holes, thesis Fig. 5.21;"
                                          " thesis run)" if below else ""))
            L.append("")
            L.append("![%s at %s: original and each tool](%s/render_%s.png)" % (mesh, what, rel_img, mesh))
            L.append("")

    # ------------------------------------------------------------ thesis
    if trows:
        L += thesis_section(a, trows)

    # ------------------------------------------------------------ per mesh
    if rows:
        L += ["## Per mesh", ""]
        L.append("Plots: log-log, x = vertices of the written result, one curve per tool. Tables: two-sided"
                 " RMS / Hausdorff in %% of the bbox diagonal; † = more than %.0f%% off the target vertex count;"
                 " bold = best of the target among on-target runs. The full rows (forward and backward"
                 " distances, faces, RSS) are in `bench/out/compare/sweep.csv`." % ON_TARGET_PCT)
        L.append("")
        for m in meshes:
            mr = [r for r in rows if r["mesh"] == m]
            first = mr[0]
            diag = next((fnum(r["bbox_diagonal"]) for r in mr if fnum(r.get("bbox_diagonal"))), None)
            L.append("### %s (`%s`, %s vertices, %s faces%s)" % (
                m, first["input"], first["input_vertices"], first["input_faces"],
                ", bbox diagonal %.6g" % diag if diag else ""))
            L.append("")
            png = os.path.join(a.img, "curves_%s.png" % m)
            mts = order(list(dict.fromkeys(r["tool"] for r in mr)), list(STYLE))
            if any(measured(r) for r in mr):
                plot_mesh(m, mr, mts, png)
                L.append("![%s error curves](%s/curves_%s.png)" % (m, rel_img, m))
                L.append("")
            mt = [t for t in targets if any(r["target_pct"] == t and r["status"] != "skipped" for r in mr)]
            L.append("| tool | " + " | ".join("%s%% (%s V)" % (t, next(r["target_vertices"] for r in mr
                                                                         if r["target_pct"] == t)) for t in mt)
                     + " | time s at %s%% |" % (mt[-1] if mt else "?"))
            L.append("|---|" + "---:|" * (len(mt) + 1))
            best = {}
            for t in mt:
                for key in ("rms", "hausdorff"):
                    vals = [fnum(r[key]) for r in mr if r["target_pct"] == t and measured(r) and on_target(r)
                            and fnum(r.get(key))]
                    best[(t, key)] = min(vals) if vals else None
            for tool in mts:
                cells = []
                for t in mt:
                    r = next((x for x in mr if x["tool"] == tool and x["target_pct"] == t), None)
                    if r is None or not measured(r):
                        cells.append(r["status"] if r else "–")
                        continue
                    parts = []
                    for key, f in (("rms", "%.3g"), ("hausdorff", "%.3g")):
                        s = f % pct(r, key)
                        if best.get((t, key)) is not None and fnum(r[key]) == best[(t, key)] and on_target(r):
                            s = "**%s**" % s
                        parts.append(s)
                    cells.append(" / ".join(parts) + ("" if on_target(r) else " † %s V" % r["out_vertices"]))
                r = next((x for x in mr if x["tool"] == tool and mt and x["target_pct"] == mt[-1]), None)
                cells.append("%.2f" % fnum(r["seconds"]) if r and fnum(r.get("seconds")) is not None else "–")
                L.append("| %s | %s |" % (tool, " | ".join(cells)))
            L.append("")
    with open(a.out + ".tmp", "w") as f:
        f.write("\n".join(L).rstrip() + "\n")
    os.replace(a.out + ".tmp", a.out)
    print("wrote %s (%d sweep runs, %d thesis runs)" % (a.out, len(rows), len(trows)), file=sys.stderr)
    return 0


def thesis_section(a, trows):
    info = {}
    ip = os.path.join(a.dir, "thesis_info.json")
    if os.path.exists(ip):
        with open(ip) as f:
            info = json.load(f)

    def inf(r, key):
        d = info.get(r.get("output", ""), {})
        return d.get(key, "–") if isinstance(d, dict) else "–"

    def inp(mesh, key):
        for k, d in info.items():
            if isinstance(d, dict) and k.endswith(next((rel for n, rel, _ in compare.THESIS if n == mesh), "\0")):
                return d.get(key, "–")
        return "–"

    L = ["## Thesis experiments (chapter 5)", ""]
    L.append("The thesis's runs where our meshes match its models, with every tool. Loops = boundary loops and"
             " comp. = connected components of the result, counted by `meshsimp info --json` (after its reader's"
             " repairs); H = two-sided Hausdorff and QE = the thesis's quadratic error (eq. 3.3), both from"
             " `meshsimp measure`, absolute units of the model (the thesis quotes absolute Metro values).")
    L.append("")
    for name, rel, targets in compare.THESIS:
        rs = [r for r in trows if r["mesh"] == name]
        if not rs:
            continue
        L.append("### %s (`%s`, %s vertices, input: %s boundary loops, %s components)" % (
            name, rel, rs[0]["input_vertices"], inp(name, "boundary_loops"), inp(name, "components")))
        L.append("")
        L.append("| target | tool | V | loops | comp. | RMS % | H % | H (abs) | QE | time s |")
        L.append("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|")
        for t in targets:
            for r in rs:
                if r["target_pct"] != t:
                    continue
                if not measured(r):
                    L.append("| %s | %s | – | – | – | – | – | – | – | %s |" % (t[:-1], r["tool"], r["status"]))
                    continue
                L.append("| %s | %s | %s%s | %s | %s | %.3f | %.3f | %.4g | %.4g | %.2f |" % (
                    t[:-1], r["tool"], r["out_vertices"], "" if on_target(r) else " †", inf(r, "boundary_loops"),
                    inf(r, "components"), pct(r, "rms"), pct(r, "hausdorff"), fnum(r["hausdorff"]),
                    fnum(r["quadratic_error"]) if fnum(r.get("quadratic_error")) is not None else float("nan"),
                    fnum(r["seconds"])))
        L.append("")
    L.append("### The thesis's own numbers next to ours")
    L.append("")
    L.append("| model | vertices | quantity | tool | thesis | here |")
    L.append("|---|---|---|---|---:|---:|")
    for mesh, t, qty, vals, where in THESIS_NUMBERS:
        tgt = t
        for tool, v in vals.items():
            r = next((x for x in trows if x["mesh"] == mesh and x["target_pct"] == tgt and x["tool"] == tool), None)
            key = "hausdorff" if qty == "Hausdorff" else "quadratic_error"
            here = "%.4g" % fnum(r[key]) if r is not None and measured(r) and fnum(r.get(key)) is not None else "–"
            L.append("| %s | %s | %s | %s | %.4g | %s |" % (mesh, t[:-1], qty, tool, v, here))
    L.append("")
    L.append("Sources: " + "; ".join("%s %s: %s" % (m, t[:-1], w) for m, t, _, _, w in THESIS_NUMBERS) + ".")
    L.append("")
    return L


if __name__ == "__main__":
    sys.exit(main())
