#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Output validity audit of benchmark results (issue 5): runs
`meshsimp check OUTPUT --reference INPUT --json` on every output listed in a
benchmark JSON (bench/out/compare/sweep.json from bench/compare, or
bench/out/core_bench.json from bench/core_bench.sh) and writes per-tool counts
to docs/AUDIT.md (and the raw results next to the JSON, *.audit.json).

  python3 scripts/check/audit_outputs.py bench/out/compare/sweep.json
  python3 scripts/check/audit_outputs.py RESULTS.json --meshes ../shared/meshes --md docs/AUDIT.md

Rows' "output" paths are relative to bench/, "input" to the meshes folder.
Python 3 standard library only; checks run two at a time.
"""
import argparse
import collections
import concurrent.futures
import datetime
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BENCH = os.path.join(ROOT, "bench")

COUNTS = ["nonmanifold_edges", "nonmanifold_vertices", "inconsistent_edges", "flipped_faces",
          "self_intersecting_pairs", "degenerate_faces", "duplicate_faces", "unreferenced_vertices"]


def check(binary, output, reference):
    cmd = [binary, "check", output, "--reference", reference, "--json", "--quiet"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return {"error": (p.stderr.strip().splitlines() or ["exit %d" % p.returncode])[-1]}
    return json.loads(p.stdout)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", help="benchmark JSON with rows (tool, mesh, target_pct, input, output)")
    ap.add_argument("--meshes", default=os.path.join(ROOT, "..", "shared", "meshes"), help="root of the inputs")
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "meshsimp"))
    ap.add_argument("--md", default=os.path.join(ROOT, "docs", "AUDIT.md"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--bench", default=BENCH, help="folder the rows' output paths are relative to")
    ap.add_argument("--reuse", action="store_true", help="reuse the *.audit.json of an earlier run (only rewrite the table)")
    a = ap.parse_args(argv)

    with open(a.results) as f:
        data = json.load(f)
    rows = [r for r in (data["rows"] if isinstance(data, dict) else data) if r.get("status") == "ok" and r.get("output")]
    todo = []
    for r in rows:
        out = os.path.join(a.bench, r["output"])
        ref = os.path.join(a.meshes, r["input"])
        if os.path.exists(out) and os.path.exists(ref):
            todo.append((r, out, ref))
    raw = os.path.splitext(a.results)[0] + ".audit.json"
    if a.reuse and os.path.exists(raw):
        with open(raw) as f:
            results = json.load(f)
    else:
        print("auditing %d of %d outputs" % (len(todo), len(rows)), file=sys.stderr)
        results = []
        with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
            futures = [(r, pool.submit(check, a.binary, out, ref)) for r, out, ref in todo]
            for i, (r, fut) in enumerate(futures, 1):
                c = fut.result()
                results.append({"tool": r["tool"], "mesh": r["mesh"], "target_pct": r["target_pct"],
                                "output": r["output"], "check": c})
                if i % 50 == 0:
                    print("  %d/%d" % (i, len(futures)), file=sys.stderr)
        with open(raw, "w") as f:
            json.dump(results, f, indent=1)

    # The inputs' own counts: outputs of non-manifold inputs inherit defects.
    inputs = sorted({(r["mesh"], os.path.join(a.meshes, r["input"])) for r, _, _ in todo})
    input_check = {mesh: check(a.binary, path, path) for mesh, path in inputs}
    manifold = {m for m, c in input_check.items()
                if "error" not in c and c["nonmanifold_edges"] == 0 and c["nonmanifold_vertices"] == 0}

    def table(subset):
        per_tool = collections.OrderedDict()
        for res in sorted(subset, key=lambda x: x["tool"]):
            t = per_tool.setdefault(res["tool"], {"outputs": 0, "errors": 0, "clean": 0,
                                                  **{k: 0 for k in COUNTS}, **{k + "_outputs": 0 for k in COUNTS}})
            t["outputs"] += 1
            c = res["check"]
            if "error" in c:
                t["errors"] += 1
                continue
            t["clean"] += bool(c.get("clean"))
            for k in COUNTS:
                t[k] += c.get(k, 0)
                t[k + "_outputs"] += c.get(k, 0) > 0
        out = ["| tool | outputs | clean | non-manifold edges | non-manifold vertices | inconsistent edges | "
               "flipped faces | self-intersecting pairs | degenerate faces | duplicate faces | unreadable |",
               "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for tool, t in per_tool.items():
            cells = ["%d (%d)" % (t[k], t[k + "_outputs"]) for k in COUNTS[:7]]
            out.append("| %s | %d | %d | %s | %d |" % (tool, t["outputs"], t["clean"], " | ".join(cells), t["errors"]))
        return out

    lines = ["# Output audit", "",
             "Generated by `scripts/check/audit_outputs.py %s` on %s: `meshsimp check OUTPUT --reference INPUT` on every"
             % (os.path.relpath(a.results, ROOT), datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")),
             "benchmark output (definitions in `audit/mesh_check.h`, [robustness.md](robustness.md#output-audit)).",
             "Each cell: total count over the tool's outputs (number of outputs with at least one in parentheses);",
             "`clean` = outputs with none of the defects; `flipped` is against the input surface.", "",
             "### Outputs of manifold inputs (%s)" % ", ".join(sorted(manifold)), ""]
    lines += table([r for r in results if r["mesh"] in manifold])
    lines += ["", "### Outputs of non-manifold inputs (%s)" % ", ".join(sorted(set(input_check) - manifold)), "",
              "These inputs have non-manifold edges and vertices of their own (last table); `meshsimp`'s reader",
              "cuts non-manifold edges apart by copying corners (positions unchanged), which leaves vertices",
              "whose triangles form several fans: those are the non-manifold vertices counted for meshsimp here.", ""]
    lines += table([r for r in results if r["mesh"] not in manifold])
    lines += ["", "The inputs (`meshsimp check INPUT`):", "",
              "| mesh | non-manifold edges | non-manifold vertices | inconsistent edges | self-intersecting pairs | degenerate faces |",
              "|---|---:|---:|---:|---:|---:|"]
    for mesh in sorted(input_check):
        c = input_check[mesh]
        if "error" in c:
            lines.append("| %s | %s |||||" % (mesh, c["error"]))
        else:
            lines.append("| %s | %d | %d | %d | %d | %d |" % (mesh, c["nonmanifold_edges"], c["nonmanifold_vertices"],
                                                             c["inconsistent_edges"], c["self_intersecting_pairs"],
                                                             c["degenerate_faces"]))
    os.makedirs(os.path.dirname(a.md), exist_ok=True)
    with open(a.md + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(a.md + ".tmp", a.md)
    print("wrote %s and %s" % (a.md, raw), file=sys.stderr)


if __name__ == "__main__":
    main()
