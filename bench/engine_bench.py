#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Engine benchmark (issue 14): our presets against CGAL and meshoptimizer.

Every scan, CAD and island mesh of ../shared/meshes/MANIFEST.tsv at 10, 2
and 1% of its vertices, each tool in turn on the same input in the same
job: times are reported as ratios to CGAL Lindstrom-Turk's time of that
cell, errors come from `meshsimp measure ORIGINAL OUTPUT --json` (Metro's
sampling, docs/measure.md): per direction, the two-sided RMS
sqrt((rms_AB^2 + rms_BA^2)/2) and the Hausdorff distance.

  python3 bench/engine_bench.py                      # everything (about an hour on 2 cores)
  python3 bench/engine_bench.py --meshes horse,fandisk --targets 2
  python3 bench/engine_bench.py --report-only        # bench/out/engine_bench.csv -> docs/RESULTS-engine.md

Peers come from bench/peers (bench/peers/build.sh). Python 3 standard
library only. The machine, its load at the start and the command line are
written into the report.
"""
import argparse
import csv
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

# name -> arguments of `meshsimp simplify` (ours) or a peer binary.
TOOLS = {
    "default": [],  # the defaults (--preset accurate): --metric smqe --qem-until 3 --fit 8 --flip-rounds 3 --fit-quartic 2
    "fast": ["--preset", "fast"],  # smqe for the last collapses, one round of flips and fitting
    "qem": ["--metric", "qem", "--fit", "0"],
    "amqe": ["--metric", "amqe", "--qem-until", "0", "--fit", "0"],
    "smqe": ["--metric", "smqe", "--qem-until", "0", "--fit", "0"],
    "cgal-lt": "peer_cgal_lt",
    "cgal-gh": "peer_cgal_gh",
    "meshopt": "peer_meshopt",
}
OURS = ["default", "fast", "qem", "amqe", "smqe"]
PEERS = ["cgal-lt", "cgal-gh", "meshopt"]
# Plain amqe/smqe (no schedule) cost minutes on the big meshes: run there
# only when asked (--slow).
SLOW = {"amqe", "smqe"}
SLOW_ABOVE_VERTICES = 40000
# The full dragon (871k faces) is the speed goal's mesh, run at 1% only.
BIG = {"scans/dragon_vrip.ply.gz": [1]}


def meshes_from_manifest(meshes_dir):
    rows = []
    with open(os.path.join(meshes_dir, "MANIFEST.tsv")) as f:
        for row in csv.DictReader(f, delimiter="\t"):
            path = row["file"]
            if not path.split("/")[0] in ("scans", "cad", "islands"):
                continue
            try:
                vertices = int(row["vertices"])
            except ValueError:
                continue
            rows.append((path, vertices))
    return rows


def short(path):
    return os.path.basename(path).split(".")[0]


def plain_input(meshes_dir, path, work):
    """Peers read plain files: decompress .gz once."""
    src = os.path.join(meshes_dir, path)
    if not src.endswith(".gz"):
        return src
    dst = os.path.join(work, "inputs", os.path.basename(src)[:-3])
    if not os.path.exists(dst):
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        subprocess.run("gzip -dc '%s' > '%s.tmp' && mv '%s.tmp' '%s'" % (src, dst, dst, dst), shell=True, check=True)
    return dst


def run_tool(tool, meshsimp, peers, src, out, target, threads):
    spec = TOOLS[tool]
    if isinstance(spec, str):
        cmd = [os.path.join(peers, spec), src, out, str(target)]
    else:
        cmd = [meshsimp, "simplify", src, out, "--vertices", str(target), "--quiet", "--overwrite"] + spec
        if threads:
            cmd += ["--threads", str(threads)]
    start = time.monotonic()
    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    seconds = time.monotonic() - start
    return p.returncode, seconds, p.stderr.strip()[-300:], cmd


def measure(meshsimp, original, out):
    p = subprocess.run([meshsimp, "measure", original, out, "--json", "--quiet"], capture_output=True, text=True)
    if p.returncode != 0:
        return None
    return json.loads(p.stdout)


def out_vertices(meshsimp, out):
    p = subprocess.run([meshsimp, "info", out, "--json"], capture_output=True, text=True)
    return json.loads(p.stdout)["vertices"] if p.returncode == 0 else ""


def bench(args):
    meshsimp = os.path.abspath(args.meshsimp)
    work = os.path.abspath(args.work)
    os.makedirs(os.path.join(work, "runs"), exist_ok=True)
    rows = []
    if args.merge and os.path.exists(args.csv):
        with open(args.csv) as f:
            rows = list(csv.DictReader(f))
    done = {(r["mesh"], r["pct"], r["tool"]) for r in rows}
    meshes = meshes_from_manifest(args.meshes_dir)
    if args.meshes:
        wanted = set(args.meshes.split(","))
        meshes = [m for m in meshes if short(m[0]) in wanted]
    tools = args.tools.split(",") if args.tools else OURS + PEERS
    load = os.getloadavg()[0]
    for path, vertices in meshes:
        pcts = BIG.get(path, [float(t) for t in args.targets.split(",")])
        if path in BIG and args.targets != "10,2,1":
            pcts = [p for p in pcts if str(p) in args.targets.split(",")]
        src = plain_input(args.meshes_dir, path, work)
        original = os.path.join(args.meshes_dir, path)
        for pct in pcts:
            target = max(4, round(pct / 100 * vertices))
            for tool in tools:
                key = (short(path), str(pct), tool)
                if key in done:
                    continue
                if tool in SLOW and vertices > SLOW_ABOVE_VERTICES and not args.slow:
                    continue
                out = os.path.join(work, "runs", "%s_%s_%s.ply" % (short(path), pct, tool))
                rc, seconds, err, cmd = run_tool(tool, meshsimp, args.peers, src, out, target, args.threads)
                row = {"mesh": short(path), "input_vertices": vertices, "pct": str(pct), "target": target,
                       "tool": tool, "status": "ok" if rc == 0 else "failed (%d): %s" % (rc, err),
                       "seconds": "%.3f" % seconds, "load1": "%.2f" % os.getloadavg()[0]}
                d = measure(meshsimp, original, out) if rc == 0 else None
                if d:
                    f, b = d["forward"], d["backward"]
                    row.update({"out_vertices": out_vertices(meshsimp, out), "rms_ab": f["rms"], "rms_ba": b["rms"],
                                "max_ab": f["max"], "max_ba": b["max"],
                                "rms": math.sqrt((f["rms"] ** 2 + b["rms"] ** 2) / 2),
                                "hausdorff": max(f["max"], b["max"]), "diagonal": d["bbox_diagonal"]})
                rows.append(row)
                print("%-22s %5s%% %-8s %8.2fs rms %.4e haus %.4e %s" % (
                    row["mesh"], pct, tool, seconds, row.get("rms", float("nan")),
                    row.get("hausdorff", float("nan")), "" if rc == 0 else row["status"]), flush=True)
                write_csv(args.csv, rows)
    return load


FIELDS = ["mesh", "input_vertices", "pct", "target", "tool", "status", "seconds", "load1", "out_vertices",
          "rms_ab", "rms_ba", "max_ab", "max_ba", "rms", "hausdorff", "diagonal"]


def write_csv(path, rows):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    os.replace(path + ".tmp", path)


def report(args, load):
    with open(args.csv) as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "ok" and r.get("rms")]
    cells = {}
    for r in rows:
        cells.setdefault((r["mesh"], r["pct"]), {})[r["tool"]] = r
    tools = [t for t in OURS + PEERS if any(t in c for c in cells.values())]

    def reached(r):
        return r.get("out_vertices") and abs(int(r["out_vertices"]) - int(r["target"])) <= 0.02 * int(r["target"])
    # The summary compares like with like: only cells where our default and
    # CGAL LT both reached the target (a tool stopped above it has more
    # vertices and so a smaller error) and where CGAL LT's error is not zero
    # (nothing to simplify: islands of single triangles).
    compared = {k: c for k, c in cells.items() if "default" in c and "cgal-lt" in c and reached(c["default"])
                and reached(c["cgal-lt"]) and float(c["cgal-lt"]["rms"]) > 1e-9 * float(c["cgal-lt"]["diagonal"])}
    loads = [float(r["load1"]) for r in rows if r.get("load1")]
    cpu = platform.machine()
    try:
        cpu = next(l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    lines = ["# Engine benchmark: presets against CGAL and meshoptimizer", "",
             "Written by `python3 bench/engine_bench.py` (%s). Machine: %s, %d cores, Python %s; "
             "1-minute load average when the runs started: %s (a load above 2 on 2 cores inflates every time; "
             "the ratios compare tools run back to back under the same load). Times are wall seconds of the whole command "
             "(reading and writing included) as ratios to CGAL Lindstrom-Turk's in the same cell; errors from "
             "`meshsimp measure ORIGINAL OUTPUT` (Metro's sampling, docs/measure.md): `rms` is the two-sided "
             "sqrt((rms_AB^2 + rms_BA^2)/2), `haus` the larger maximum."
             % (" ".join(sys.argv[1:]) or "no options", cpu, os.cpu_count(), platform.python_version(),
                "%.2f to %.2f" % (min(loads), max(loads)) if loads else "%.2f" % load), "",
             "Presets: `default` = `meshsimp simplify` with no options (`--preset accurate`: smqe, "
             "`--qem-until 3 --fit 8 --flip-rounds 3 --fit-quartic 2`); `fast` = `--preset fast` (smqe, "
             "`--qem-until 1.3 --fit 3 --flip-rounds 1 --fit-quartic 0`); `qem`, `amqe`, `smqe` = the plain "
             "metrics (`--qem-until 0 --fit 0`). Peers: bench/README.md.", ""]
    if args.note:
        lines += ["Note on this run: " + args.note, ""]
    # Summary: ratios to CGAL LT and to the best peer.
    lines += ["## Summary over %d of %d cells" % (len(compared), len(cells)), "",
              "Cells where our default or CGAL LT stopped more than 2%% off the target (non-manifold inputs, "
              "issue 12) or where CGAL LT's error is zero are left out of the summary: %s. In every ratio a "
              "peer that stopped early is still compared as it is." % (", ".join(
                  "%s %s%%" % k for k in sorted(set(cells) - set(compared))) or "none"), "",
              "| tool | rms / CGAL LT median | worst | rms / best peer median | worst | haus / best peer median | worst | time / CGAL LT median | worst |",
              "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for t in tools:
        r_lt, r_best, h_best, t_lt = [], [], [], []
        for c in compared.values():
            if t not in c:
                continue
            peers = [c[p] for p in PEERS if p in c and p != t]
            r_lt.append(float(c[t]["rms"]) / max(float(c["cgal-lt"]["rms"]), 1e-300))
            if peers:
                r_best.append(float(c[t]["rms"]) / max(min(float(p["rms"]) for p in peers), 1e-300))
                h_best.append(float(c[t]["hausdorff"]) / max(min(float(p["hausdorff"]) for p in peers), 1e-300))
            t_lt.append(float(c[t]["seconds"]) / max(float(c["cgal-lt"]["seconds"]), 1e-3))

        def fmt(v):
            return ("%.2f | %.2f" % (statistics.median(v), max(v))) if v else "- | -"
        lines.append("| %s | %s | %s | %s | %s |" % (t, fmt(r_lt), fmt(r_best), fmt(h_best), fmt(t_lt)))
    lines += ["", "## Every cell", "",
              "rms and haus in % of the bounding-box diagonal; time in seconds (ratio to CGAL LT).", "",
              "| mesh | % | target | " + " | ".join(tools) + " |",
              "| --- | ---: | ---: | " + " | ".join("---:" for _ in tools) + " |"]
    for (mesh, pct), c in sorted(cells.items(), key=lambda kv: (kv[0][0], -float(kv[0][1]))):
        lt = float(c["cgal-lt"]["seconds"]) if "cgal-lt" in c else None
        cols = []
        for t in tools:
            if t not in c:
                cols.append("-")
                continue
            r = c[t]
            d = float(r["diagonal"])
            s = float(r["seconds"])
            missed = r.get("out_vertices") and abs(int(r["out_vertices"]) - int(r["target"])) > 0.02 * int(r["target"])
            cols.append("%.4f / %.3f<br>%.2fs%s%s" % (100 * float(r["rms"]) / d, 100 * float(r["hausdorff"]) / d, s,
                                                     " (%.1fx)" % (s / lt) if lt else "",
                                                     "<br>† %s v" % r["out_vertices"] if missed else ""))
        target = next(iter(c.values()))["target"]
        lines.append("| %s | %s | %s | %s |" % (mesh, pct, target, " | ".join(cols)))
    lines += ["", "Each cell: rms / haus (% of diagonal), wall time (ratio to CGAL LT); † the output's vertex "
              "count when it is more than 2% off the target (the tool stopped early: a coarser target is easier).",
              "Rerun: `bash bench/peers/build.sh && python3 bench/engine_bench.py` (add `--slow` for plain "
              "amqe/smqe on meshes above %d vertices)." % SLOW_ABOVE_VERTICES, ""]
    with open(args.report + ".tmp", "w") as f:
        f.write("\n".join(lines))
    os.replace(args.report + ".tmp", args.report)
    print("wrote", args.report)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--meshes", help="comma list of short names (horse,fandisk,...); default: all of the manifest")
    p.add_argument("--targets", default="10,2,1", help="comma list of %% of the input vertices")
    p.add_argument("--tools", help="comma list of " + ",".join(TOOLS))
    p.add_argument("--slow", action="store_true", help="plain amqe/smqe on the big meshes too")
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--meshsimp", default=os.path.join(ROOT, "build", "meshsimp"))
    p.add_argument("--meshes-dir", default=os.path.join(ROOT, "..", "shared", "meshes"))
    p.add_argument("--peers", default=os.path.join(HERE, "out", "peers-build"))
    p.add_argument("--work", default=os.path.join(HERE, "out", "engine_bench"))
    p.add_argument("--csv", default=os.path.join(HERE, "out", "engine_bench.csv"))
    p.add_argument("--report", default=os.path.join(ROOT, "docs", "RESULTS-engine.md"))
    p.add_argument("--merge", action="store_true", help="keep the rows of an existing CSV, run only the missing ones")
    p.add_argument("--report-only", action="store_true")
    p.add_argument("--note", help="a sentence for the report's header (how the run went)")
    args = p.parse_args()
    if not os.path.isdir(args.meshes_dir):
        print("engine_bench: no meshes at %s (../shared is not on a user's machine): nothing to do" % args.meshes_dir)
        return 0
    load = os.getloadavg()[0]
    if not args.report_only:
        if load > 0.5:
            print("engine_bench: load average %.2f: times will be noisy" % load, file=sys.stderr)
        load = bench(args)
    report(args, load)
    return 0


if __name__ == "__main__":
    sys.exit(main())
