#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Comparison report: meshsimp (qem, amqe, smqe) against the Debian peers on
the scans/ and cad/ meshes of ../shared/meshes at a sweep of vertex counts,
the thesis's chapter 5 experiments, renders, and docs/COMPARE.md.

Run through bench/compare (which installs and builds the peers first):

    bench/compare                 # everything (about 45 min on the 2-core machine)
    bench/compare --quick         # fandisk + beethoven at 10% and 1%, bones to 444: minutes
    bench/compare --steps report  # only regenerate docs/COMPARE.md, plots and renders' page

Steps (--steps, comma list, default all): sweep, thesis, render, report.
The runs themselves are bench/core_bench.py's (same tools, timing, peak RSS,
`meshsimp measure ORIGINAL OUT --json`), with its MESHES/targets replaced and
its output under bench/out/compare/ (full) or bench/out/compare-quick/.
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys

BENCH = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(BENCH)
sys.path.insert(0, BENCH)
import core_bench as cb  # noqa: E402

SWEEP = ["50", "20", "10", "5", "2", "1", "0.5"]
MIN_TARGET = 20  # below this many vertices a target says nothing about a simplifier
# Meshes of scans/ and cad/ left out of the sweep, and why (the sweep must stay under an hour).
SKIP = {
    "scans/dragon_vrip.ply.gz": "437,645 vertices: 7 targets x 8 tools would take well over an hour on 2 cores "
                                "(the full-dragon speed runs are in RESULTS.md)",
    "scans/dragon_vrip_res2.ply.gz": "100,250 vertices: about 25 minutes of the hour for one mesh; its 10%, 2% "
                                     "and 1% runs are in RESULTS.md",
}
# Thesis chapter 5 experiments: (name, path, vertex targets)
THESIS = [
    ("horse", "scans/horse.off", ["801v", "411v", "161v"]),
    ("bunny", "scans/bun_zipper.ply", ["1000v", "500v"]),
    ("bones", "islands/bones.off", ["444v"]),
    ("fandisk", "cad/fandisk.off", ["1000v", "500v", "250v"]),
    # 1405 and 405: the counts the thesis's text quotes Hausdorff values at
    ("beethoven", "scans/beethoven.ply", ["1505v", "1405v", "1005v", "505v", "405v"]),
]
# Renders: (mesh, target, camera azimuth, elevation, view-up axis); targets ending in v are
# thesis runs (the bunny's base from below, with its holes: thesis Fig. 5.21)
RENDERS = [
    ("bun_zipper", "1", 0, 10, "y"),
    ("horse", "1", 90, 10, "y"),
    ("fandisk", "2", 40, 30, "y"),
    ("bunny", "500v", 20, -75, "y"),
]
QUICK_MESHES = ["fandisk", "beethoven"]
QUICK_TARGETS = ["10", "1"]


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def manifest(meshes_dir):
    """scans/ and cad/ rows of MANIFEST.tsv: [(name, rel, vertices)]."""
    out = []
    with open(os.path.join(meshes_dir, "MANIFEST.tsv"), newline="") as f:
        for r in csv.DictReader(f, delimiter="\t"):
            rel = r["file"]
            if rel.split("/")[0] not in ("scans", "cad"):
                continue
            name = os.path.basename(rel).split(".")[0]
            out.append((name, rel, int(r["vertices"] or 0)))
    return out


def sh(cmd, **kw):
    log("$ " + " ".join(cmd))
    return subprocess.call(cmd, **kw)


def step_sweep(a, dirs):
    meshes = [(n, rel) for n, rel, _ in manifest(a.meshes_dir) if rel not in SKIP]
    if a.quick:
        meshes = [m for m in meshes if m[0] in QUICK_MESHES]
    cb.MESHES = meshes
    args = ["--work", dirs["work"], "--csv", dirs["csv"], "--json", dirs["json"],
            "--targets", ",".join(QUICK_TARGETS if a.quick else SWEEP),
            "--min-target", str(MIN_TARGET), "--timeout", str(a.timeout), "--meshes-dir", a.meshes_dir,
            "--meshsimp", a.meshsimp, "--command-line", a.command_line]
    if a.meshes:
        args += ["--meshes", a.meshes]
    if a.tools:
        args += ["--tools", a.tools]
    if a.merge:
        args += ["--merge"]
    return cb.main(args)


def step_thesis(a, dirs):
    if not a.merge:
        for p in (dirs["thesis_csv"], dirs["thesis_json"]):
            if os.path.exists(p):
                os.remove(p)
    cb.MESHES = [(n, rel) for n, rel, _ in THESIS]
    rc = 0
    for name, rel, targets in THESIS:
        if (a.quick and name != "bones") or (a.meshes and name not in a.meshes.split(",")):
            continue
        args = ["--work", dirs["work"], "--csv", dirs["thesis_csv"], "--json", dirs["thesis_json"],
                "--meshes", name, "--targets", ",".join(targets), "--merge",
                "--timeout", str(a.timeout), "--meshes-dir", a.meshes_dir, "--meshsimp", a.meshsimp,
                "--command-line", a.command_line]
        if a.tools:
            args += ["--tools", a.tools]
        rc = cb.main(args) or rc
    # boundary loops and components of every output (and input) with `meshsimp info --json`
    info = {}
    with open(dirs["thesis_csv"], newline="") as f:
        rows = list(csv.DictReader(f))
    paths = {os.path.join(a.meshes_dir, rel) for _, rel, _ in THESIS}
    paths |= {os.path.join(BENCH, r["output"]) for r in rows if r["status"] == "ok"}
    for p in sorted(paths):
        if not os.path.exists(p):
            continue
        r = subprocess.run([a.meshsimp, "info", p, "--json"], capture_output=True, text=True)
        obj = cb.first_json_object(r.stdout) if r.returncode == 0 else None
        info[os.path.relpath(p, BENCH) if p.startswith(BENCH) else p] = obj or {"error": r.stderr.strip()[-300:]}
    with open(dirs["thesis_info"] + ".tmp", "w") as f:
        json.dump(info, f, indent=1)
    os.replace(dirs["thesis_info"] + ".tmp", dirs["thesis_info"])
    return rc


def step_render(a, dirs):
    """Colour the ORIGINAL by its distance to each result (`meshsimp measure
    RESULT ORIGINAL --colored`: per-vertex quality = distance to the result),
    then bench/render.py draws the panels (VTK under xvfb-run)."""
    rows = []
    for path in (dirs["csv"], dirs["thesis_csv"]):
        if os.path.exists(path):
            with open(path, newline="") as f:
                rows += list(csv.DictReader(f))
    spec = []
    os.makedirs(os.path.join(dirs["work"], "render"), exist_ok=True)
    renders = RENDERS
    if a.quick:
        renders = [(m, QUICK_TARGETS[-1], az, el, up) for m, _, az, el, up in RENDERS if m in QUICK_MESHES]
    if a.meshes:
        renders = [x for x in renders if x[0] in a.meshes.split(",")]
    for mesh, pct, azim, elev, up in renders:
        rs = [r for r in rows if r["mesh"] == mesh and r["target_pct"] == pct and r["status"] == "ok"]
        if not rs:
            continue
        orig = os.path.join(a.meshes_dir, rs[0]["input"])
        item = {"mesh": mesh, "pct": pct, "azim": azim, "elev": elev, "up": up,
                "bbox_diagonal": float(rs[0]["bbox_diagonal"]), "original": orig, "tools": []}
        src = orig
        if orig.endswith(".gz"):
            src = os.path.join(dirs["work"], "inputs", os.path.basename(orig)[:-3])
        colored_orig = os.path.join(dirs["work"], "render", "%s_original.ply" % mesh)
        os.makedirs(os.path.dirname(colored_orig), exist_ok=True)
        # the original itself as PLY (distance 0): measure it against itself
        if sh([a.meshsimp, "measure", src, src, "--colored", colored_orig, "--overwrite", "--quiet",
               "--samples", "1000"], stdout=subprocess.DEVNULL) != 0:
            continue
        item["original_ply"] = colored_orig
        for r in rs:
            out = os.path.join(BENCH, r["output"])
            col = os.path.join(dirs["work"], "render", "%s_%s_%s.dist.ply" % (mesh, pct, r["tool"]))
            fresh = os.path.exists(col) and os.path.getmtime(col) >= os.path.getmtime(out)
            if not fresh and sh([a.meshsimp, "measure", out, orig, "--colored", col, "--overwrite", "--quiet"],
                                stdout=subprocess.DEVNULL) != 0:
                continue
            item["tools"].append({"tool": r["tool"], "result": out, "colored": col,
                                  "vertices": int(r["out_vertices"]), "faces": int(r["out_faces"]),
                                  "rms": float(r["rms"]), "hausdorff": float(r["hausdorff"])})
        spec.append(item)
    spec_path = os.path.join(dirs["work"], "render", "spec.json")
    with open(spec_path, "w") as f:
        json.dump(spec, f, indent=1)
    os.makedirs(dirs["img"], exist_ok=True)
    return sh(["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", a.python, os.path.join(BENCH, "render.py"),
               spec_path, dirs["img"]])


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true",
                   help="%s at %s%%, bones to 444, fandisk render at 1%%; output under bench/out/compare-quick"
                        % ("+".join(QUICK_MESHES), "%, ".join(QUICK_TARGETS)))
    p.add_argument("--steps", default="sweep,thesis,render,report")
    p.add_argument("--meshes", default="", help="sweep only these (names: file names without extension); "
                                                "for the thesis step: horse, bunny, bones, fandisk, beethoven")
    p.add_argument("--tools", default="", help="as core_bench.py --tools")
    p.add_argument("--merge", action="store_true", help="keep earlier rows, replace only the runs done now")
    p.add_argument("--timeout", type=int, default=1200, help="seconds per run")
    p.add_argument("--meshsimp", default=os.environ.get("MESHSIMP", os.path.join(ROOT, "build", "meshsimp")))
    p.add_argument("--meshes-dir", default=os.environ.get(
        "MESHSIMP_MESHES", os.path.join(os.path.dirname(ROOT), "shared", "meshes")))
    p.add_argument("--python", default="/usr/bin/python3",
                   help="Debian python with python3-matplotlib, python3-numpy, python3-vtk9")
    a = p.parse_args()
    a.command_line = " ".join(["bench/compare"] + sys.argv[1:])
    steps = [s.strip() for s in a.steps.split(",") if s.strip()]
    bad = [s for s in steps if s not in ("sweep", "thesis", "render", "report")]
    if bad:
        p.error("unknown step(s) %s" % ",".join(bad))
    if not os.path.isdir(a.meshes_dir):
        log("compare: %s absent (../shared not present); nothing to run" % a.meshes_dir)
        return 0
    tag = "compare-quick" if a.quick else "compare"
    out = os.path.join(cb.OUT, tag)
    dirs = {"work": out, "csv": os.path.join(out, "sweep.csv"), "json": os.path.join(out, "sweep.json"),
            "thesis_csv": os.path.join(out, "thesis.csv"), "thesis_json": os.path.join(out, "thesis.json"),
            "thesis_info": os.path.join(out, "thesis_info.json"),
            "img": os.path.join(out, "img") if a.quick else os.path.join(ROOT, "docs", "img", "compare"),
            "md": os.path.join(out, "COMPARE.md") if a.quick else os.path.join(ROOT, "docs", "COMPARE.md")}
    os.makedirs(out, exist_ok=True)
    rc = 0
    if "sweep" in steps:
        rc = step_sweep(a, dirs) or rc
    if "thesis" in steps:
        rc = step_thesis(a, dirs) or rc
    if "render" in steps:
        rc = step_render(a, dirs) or rc
    if "report" in steps:
        cmd = [a.python, os.path.join(BENCH, "make_compare.py"), "--dir", out, "--img", dirs["img"],
               "--out", dirs["md"], "--meshes-dir", a.meshes_dir]
        if a.quick:
            cmd.append("--quick")
        rc = sh(cmd) or rc
    log("compare: results in %s%s" % (out, "" if a.quick else "; report docs/COMPARE.md"))
    return rc


if __name__ == "__main__":
    sys.exit(main())
