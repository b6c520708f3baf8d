#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Cross-check `meshsimp measure` against MeshLab's "Hausdorff Distance" filter.

    scripts/check/crosscheck_meshlab.py [--build DIR] [--out DIR] [--tolerance PCT]
                                [--samples-factor K] [--model NAME=PATH ...]
                                [--targets 10,2,1] [--no-default-models]

For each model: MeshLab prepares A (unreferenced vertices removed, scaled to a
1000-unit bbox side so its %f log lines keep six significant digits);
`meshsimp simplify A B --vertices N --quiet` makes B at each target (percent of
A's vertices); then both tools measure A->B and B->A on the same two files.

Sampling is matched to Metro's composition (what `meshsimp measure` uses,
docs/measure.md): all vertices, then L*sqrt(rho) edge samples, then the face
samples. MeshLab's filter has a single SampleNum for edges and faces, so it
runs once per sample kind with SampleNum = our count of that kind (taken from
`meshsimp measure --json`), and the per-kind sums are added into one result
per direction: count-weighted mean, quadratic RMS, max of maxima. MeshLab's
face samples are Monte Carlo, ours stratified: the face part is the noise.

Prints a Markdown table (also written to OUT/table.md, rows in OUT/rows.json).
Exit 0 when every max / mean / RMS is within the tolerance, 1 if not, 77 if
meshlabserver or xvfb-run is missing (ctest's skip code), 2 on other errors.
"""
import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SHARED = os.path.join(os.path.dirname(ROOT), "shared", "meshes")
MAXDIST = 100000  # absolute, far above any distance at a 1000-unit scale

DEFAULT_MODELS = [
    ("bunny", os.path.join(SHARED, "scans", "bun_zipper.ply")),
    ("horse", os.path.join(SHARED, "scans", "horse.off")),
    ("fandisk", os.path.join(SHARED, "cad", "fandisk.off")),
    ("dragon_vrip_res3", os.path.join(SHARED, "scans", "dragon_vrip_res3.ply.gz")),
]

BLOCK = re.compile(r"Sampled (\d+) pts \(rng: \d+\) on (\S+) searched closest on (\S+)\s*\n\s*"
                   r"min : ([-\d.eE+]+)\s+max ([-\d.eE+]+)\s+mean : ([-\d.eE+]+)\s+RMS : ([-\d.eE+]+)")


def fail(message, code=2):
    print("crosscheck: " + message, file=sys.stderr)
    sys.exit(code)


def run(cmd, log=None):
    with open(log, "w") if log else open(os.devnull, "w") as out:
        r = subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT)
    if r.returncode != 0:
        fail("failed (%d): %s%s" % (r.returncode, " ".join(cmd), (", see " + log) if log else ""))


def meshlab(log, *args):
    if os.path.exists(log):  # meshlabserver appends to its log: a rerun would read two runs
        os.remove(log)
    run(["xvfb-run", "-a", "meshlabserver", *args, "-l", log], log + ".out")


def meshlab_blocks(log_path):
    """The Hausdorff results in the log, in filter order. meshlabserver
    rewrites the whole log so far after each filter: keep each result once,
    in the order of its first appearance."""
    blocks = []
    for m in BLOCK.finditer(open(log_path).read()):
        b = (int(m.group(1)), os.path.basename(m.group(2)), os.path.basename(m.group(3)),
             float(m.group(5)), float(m.group(6)), float(m.group(7)))
        if b not in blocks:
            blocks.append(b)
    return blocks


def combine(parts):
    n = sum(p[0] for p in parts)
    return {"samples": n, "max": max(p[3] for p in parts),
            "mean": sum(p[0] * p[4] for p in parts) / n,
            "rms": math.sqrt(sum(p[0] * p[5] ** 2 for p in parts) / n)}


def pct(ours, ref):
    return 0.0 if ours == ref else 100.0 * (ours - ref) / abs(ref)


def measure_pair(args, meshsimp, a, b, out, tag):
    """Returns rows for A->B and B->A."""
    ours_json = os.path.join(out, tag + "_meshsimp.json")
    cmd = [meshsimp, "measure", "-q", "--json", a, b]
    if args.samples_factor != 10:
        fa = json.loads(subprocess.check_output([meshsimp, "info", "-q", "--json", a]))["faces"]
        fb = json.loads(subprocess.check_output([meshsimp, "info", "-q", "--json", b]))["faces"]
        cmd += ["--samples", str(args.samples_factor * max(fa, fb))]
    t0 = time.time()
    ours = json.loads(subprocess.check_output(cmd))
    t_ours = time.time() - t0
    json.dump(ours, open(ours_json, "w"), indent=1)
    subst = {"@MAXDIST@": str(MAXDIST)}
    for side, p in (("forward", "A"), ("backward", "B")):
        s = ours[side]
        subst["@%sV@" % p] = str(s["vertex_samples"])
        subst["@%sE@" % p] = str(s["edge_samples"])
        subst["@%sF@" % p] = str(s["face_samples"])
        for k in ("vertex_samples", "edge_samples", "face_samples"):
            if s[k] == 0:  # SampleNum 0 would divide by zero in MeshLab's edge sampler
                fail("%s %s has no %s; this script needs all three kinds" % (tag, side, k))
    script = open(os.path.join(HERE, "meshlab", "hausdorff_metro.mlx")).read()
    for k, v in subst.items():
        script = script.replace(k, v)
    mlx = os.path.join(out, tag + "_hausdorff.mlx")
    open(mlx, "w").write(script)
    log = os.path.join(out, tag + "_hausdorff.log")
    t0 = time.time()
    meshlab(log, "-i", a, "-i", b, "-s", mlx)
    t_ml = time.time() - t0
    blocks = meshlab_blocks(log)
    if len(blocks) != 6:
        fail("expected 6 Hausdorff results in %s, found %d" % (log, len(blocks)))
    rows = []
    for i, (label, side, src, dst) in enumerate((("A->B", "forward", a, b), ("B->A", "backward", b, a))):
        parts = blocks[3 * i:3 * i + 3]
        for p in parts:
            if (p[1], p[2]) != (os.path.basename(src), os.path.basename(dst)):
                fail("unexpected order of results in " + log)
        ml = combine(parts)
        s = ours[side]
        rows.append({"pair": tag, "dir": label, "ours": {k: s[k] for k in ("max", "mean", "rms", "samples")},
                     "meshlab": ml, "kinds": [s["vertex_samples"], s["edge_samples"], s["face_samples"]],
                     "meshlab_kinds": [p[0] for p in parts],
                     "diff": {k: pct(s[k], ml[k]) for k in ("max", "mean", "rms")},
                     "seconds": [t_ours, t_ml], "bbox_diagonal": ours["bbox_diagonal"],
                     "two_sided_rms": ours["rms"]})
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "out", "crosscheck"))
    ap.add_argument("--tolerance", type=float, default=1.0, help="percent (default 1)")
    ap.add_argument("--samples-factor", type=int, default=10,
                    help="samples per direction = K x the larger face count (default 10, Metro's)")
    ap.add_argument("--model", action="append", default=[], metavar="NAME=PATH")
    ap.add_argument("--no-default-models", action="store_true")
    ap.add_argument("--targets", default="10,2,1", help="percent of A's vertices (default 10,2,1)")
    ap.add_argument("--simplify-args", default="",
                    help="extra arguments for `meshsimp simplify` making B")
    ap.add_argument("--fixed-outputs", metavar="DIR",
                    help="take B from DIR/<name>_<t>pct.ply where it exists instead of simplifying: the ctest pins "
                         "the outputs its tolerance was checked on, whatever the engine does now")
    args = ap.parse_args()

    for tool in ("meshlabserver", "xvfb-run"):
        if shutil.which(tool) is None:
            fail(tool + " not found (bench/install-peers.sh installs it); skipped", 77)
    meshsimp = os.path.join(args.build, "meshsimp")
    if not os.access(meshsimp, os.X_OK):
        fail(meshsimp + " not built")
    os.makedirs(args.out, exist_ok=True)
    models = [] if args.no_default_models else list(DEFAULT_MODELS)
    models += [tuple(m.split("=", 1)) for m in args.model]
    targets = [float(t) for t in args.targets.split(",")]

    rows = []
    for name, source in models:
        if not os.path.exists(source):
            print("crosscheck: %s not present, skipping %s" % (source, name), file=sys.stderr)
            continue
        print("== " + name, file=sys.stderr)
        src = source
        if source.endswith(".gz"):
            src = os.path.join(args.out, name + "_input." + source[:-3].rsplit(".", 1)[-1])
            with open(src, "wb") as f:
                subprocess.run(["gzip", "-dc", source], stdout=f, check=True)
        a = os.path.join(args.out, name + "_orig.ply")
        meshlab(os.path.join(args.out, name + "_prep.log"), "-i", src, "-o", a, "-s",
                os.path.join(HERE, "meshlab", "prep.mlx"))
        va = json.loads(subprocess.check_output([meshsimp, "info", "-q", "--json", a]))["vertices"]
        for t in targets:
            n = max(4, int(round(va * t / 100.0)))
            b = os.path.join(args.out, "%s_%gpct.ply" % (name, t))
            fixed = os.path.join(args.fixed_outputs or "", os.path.basename(b))
            if args.fixed_outputs and os.path.exists(fixed):
                shutil.copyfile(fixed, b)
            else:
                run([meshsimp, "simplify", a, b, "--vertices", str(n), "--quiet", "--overwrite"] +
                    args.simplify_args.split())
            rows += measure_pair(args, meshsimp, a, b, args.out, "%s_%gpct" % (name, t))
            for r in rows[-2:]:
                r.update({"model": name, "target": "%g%% (%d v)" % (t, n)})

    json.dump(rows, open(os.path.join(args.out, "rows.json"), "w"), indent=1)
    lines = ["| mesh | target | dir | samples v / e / f | max ours | max MeshLab | diff | mean ours | mean MeshLab "
             "| diff | RMS ours | RMS MeshLab | diff |",
             "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    bad = []
    for r in rows:
        d = r["diff"]
        flag = {k: (" **!**" if abs(d[k]) > args.tolerance else "") for k in d}
        if any(flag.values()):
            bad.append("%s %s" % (r["pair"], r["dir"]))
        o, m = r["ours"], r["meshlab"]
        lines.append("| %s | %s | %s | %s | %.6g | %.6g | %+.2f%%%s | %.6g | %.6g | %+.2f%%%s | %.6g | %.6g | %+.2f%%%s |" % (
            r["model"], r["target"], r["dir"], " / ".join(map(str, r["kinds"])),
            o["max"], m["max"], d["max"], flag["max"], o["mean"], m["mean"], d["mean"], flag["mean"],
            o["rms"], m["rms"], d["rms"], flag["rms"]))
    table = "\n".join(lines) + "\n"
    open(os.path.join(args.out, "table.md"), "w").write(table)
    print(table, end="")
    if not rows:
        fail("no model was present", 77)
    worst = max(abs(v) for r in rows for v in r["diff"].values())
    if bad:
        print("\nDISAGREE (> %g%%): %s; worst %.2f%%" % (args.tolerance, ", ".join(bad), worst))
        sys.exit(1)
    print("\nall max / mean / RMS within %g%% (worst %.2f%%)" % (args.tolerance, worst))


if __name__ == "__main__":
    main()
