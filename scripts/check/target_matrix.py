#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Issue 12's "Done when" matrix: every mesh of the shared corpus (scans, cad,
islands, textured) simplified to 10%, 2% and 1% of its vertices, then
`meshsimp check --reference INPUT` on the output. One table row per cell:

  mesh, pct, input vertices, target, reached (written vertices), ok (within
  1% of the target), stop reason, the rules that refused the edges left (when
  the target was missed), the output's topological floor (the report's
  "topological_floor": the fewest vertices collapses keeping its topology can
  leave), non-manifold edges and vertices input -> output, flipped faces,
  self-intersecting pairs input -> output.

A cell passes when it reaches its target within 1% or says why not (stop
reason, refusal counts and the floor are in the report), with no new
non-manifold edge and no flipped face. ok: yes (reached), topology (missed,
the floor is above the target), rules (missed, the floor allows the target:
the refusals say which rules stopped it), NO (a defect, or no reason).

  scripts/check/target_matrix.py --meshsimp build/meshsimp [--meshes DIR]
      [--only NAME,...] [--skip NAME,...] [--pcts 10,2,1] [--out DIR]
      [--extra "--no-self-intersections"] [--csv FILE]

Outputs and reports go to --out (default a temporary directory). Runs under
`nice -n 15`; no timing is taken (wall-clock numbers here would be noise).
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

CATEGORIES = ("scans/", "cad/", "islands/", "textured/")


def corpus(meshes_dir):
    rows = []
    with open(os.path.join(meshes_dir, "MANIFEST.tsv")) as f:
        for row in csv.DictReader(f, delimiter="\t"):
            path = row["file"]
            if path.startswith(CATEGORIES):
                rows.append(path)
    return rows


def run(cmd):
    return subprocess.run(["nice", "-n", "15"] + cmd, capture_output=True, text=True)


def check(meshsimp, path, reference=None):
    cmd = [meshsimp, "check", path, "--json", "-q"]
    if reference:
        cmd += ["--reference", reference]
    r = run(cmd)
    if r.returncode != 0:
        return None
    return json.loads(r.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--meshsimp", default="build/meshsimp")
    ap.add_argument("--meshes", default="/work/shared/meshes")
    ap.add_argument("--only", default="")
    ap.add_argument("--skip", default="")
    ap.add_argument("--pcts", default="10,2,1")
    ap.add_argument("--out", default="")
    ap.add_argument("--extra", default="", help="more simplify options, one string")
    ap.add_argument("--csv", default="")
    a = ap.parse_args()
    out = a.out or tempfile.mkdtemp(prefix="target_matrix.")
    os.makedirs(out, exist_ok=True)
    only = [s for s in a.only.split(",") if s]
    skip = [s for s in a.skip.split(",") if s]
    pcts = [float(p) for p in a.pcts.split(",")]

    header = ("mesh", "pct", "input_v", "target", "reached", "ok", "stop_reason", "refused", "floor",
              "nm_edges", "nm_vertices", "flipped", "self_int")
    print("\t".join(header), flush=True)
    rows = []
    failures = 0
    for rel in corpus(a.meshes):
        name = os.path.basename(rel).split(".")[0]
        if (only and name not in only) or name in skip:
            continue
        src = os.path.join(a.meshes, rel)
        before = check(a.meshsimp, src)
        for pct in pcts:
            tag = f"{name}_{pct:g}"
            dst = os.path.join(out, tag + ".ply")
            rep = os.path.join(out, tag + ".json")
            r = run([a.meshsimp, "simplify", src, dst, "--ratio", str(pct / 100), "--report", rep,
                     "--overwrite", "-q"] + a.extra.split())
            if r.returncode != 0:
                rows.append((name, f"{pct:g}", "", "", "", "FAIL", f"exit {r.returncode}: {r.stderr.strip()[:80]}",
                             "", "", "", "", "", ""))
                print("\t".join(rows[-1]), flush=True)
                failures += 1
                continue
            report = json.load(open(rep))
            n_in = report["input"]["vertices"]
            target = max(1, round(pct / 100 * n_in))
            reached = report["output"]["vertices"]
            within = reached <= target * 1.01
            refused = {k: v for k, v in report.get("refused", {}).items() if v}
            refused_text = "" if within else ",".join(f"{k}:{v}" for k, v in sorted(refused.items(), key=lambda kv: -kv[1]))
            after = check(a.meshsimp, dst, src)
            if before and after:
                nm_e = f"{before['nonmanifold_edges']}->{after['nonmanifold_edges']}"
                nm_v = f"{before['nonmanifold_vertices']}->{after['nonmanifold_vertices']}"
                flipped = str(after["flipped_faces"])
                si = f"{before['self_intersecting_pairs']}->{after['self_intersecting_pairs']}"
                new_nm = after["nonmanifold_edges"] > before["nonmanifold_edges"]
                bad = new_nm or after["flipped_faces"] > 0
            else:
                nm_e = nm_v = flipped = si = "?"
                bad = True
            floor = report.get("topological_floor") or {}
            floor_text = "" if within or not floor else (
                f"{floor['vertices']} ({floor['boundary_loops']} loops, {floor['components']} comp., "
                f"genus {floor['genus']}" + (f", {floor['nonmanifold_components']} not manifold" if
                                             floor["nonmanifold_components"] else "") + ")")
            explained = within or (not report.get("target_reached", True) and report.get("stop_reason") and floor)
            if bad or not explained:
                ok = "NO"
            elif within:
                ok = "yes"
            else:
                ok = "topology" if floor["vertices"] > target else "rules"
            if ok == "NO":
                failures += 1
            rows.append((name, f"{pct:g}", str(n_in), str(target), str(reached), ok, report.get("stop_reason", ""),
                         refused_text, floor_text, nm_e, nm_v, flipped, si))
            print("\t".join(rows[-1]), flush=True)
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            w.writerows(rows)
    counts = {k: sum(1 for r in rows if r[5] == k) for k in ("yes", "topology", "rules")}
    print(f"# {len(rows)} cells; yes (within 1% of the target, no new non-manifold edge, no flipped face): "
          f"{counts['yes']}; topology (missed, the reported floor is above the target): {counts['topology']}; "
          f"rules (missed, the floor allows it, refusals reported): {counts['rules']}; NO: {failures}", flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
