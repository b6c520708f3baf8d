#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Output validity audit of benchmark results (issues 5, 12): runs
`meshsimp check OUTPUT --reference INPUT --json` on every output listed in a
benchmark JSON (bench/out/compare/sweep.json from bench/compare, or
bench/out/core_bench.json from bench/core_bench.sh) or in bench/engine_bench.py's
CSV, and writes per-tool counts to docs/AUDIT.md (and the raw results next to
the JSON or CSV, *.audit.json).

  python3 scripts/check/audit_outputs.py bench/out/compare/sweep.json
  python3 scripts/check/audit_outputs.py RESULTS.json --meshes ../shared/meshes --md docs/AUDIT.md
  python3 scripts/check/audit_outputs.py bench/out/engine_bench.csv --runs bench/out/engine_bench/runs \
      --previous docs/AUDIT.md

A JSON's rows' "output" paths are relative to bench/, "input" to the meshes
folder. A CSV's rows (mesh, pct, tool, status) name the outputs
RUNS/MESH_PCT_TOOL.ply as engine_bench writes them and the inputs by their
MANIFEST.tsv entry; our presets are listed as meshsimp-TOOL. --previous keeps
an earlier AUDIT.md's rows for meshsimp and for the tools this run does not
have, marked with that file's date, beside the new ones.
Python 3 standard library only; checks run two at a time.
"""
import argparse
import collections
import concurrent.futures
import csv
import datetime
import json
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BENCH = os.path.join(ROOT, "bench")

# engine_bench's tools that are meshsimp presets (bench/engine_bench.py OURS).
OUR_PRESETS = {"default", "fast", "qem", "amqe", "smqe"}

COUNTS = ["nonmanifold_edges", "nonmanifold_vertices", "inconsistent_edges", "flipped_faces",
          "self_intersecting_pairs", "degenerate_faces", "duplicate_faces", "unreferenced_vertices"]


def check(binary, output, reference):
    cmd = [binary, "check", output, "--reference", reference, "--json", "--quiet"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return {"error": (p.stderr.strip().splitlines() or ["exit %d" % p.returncode])[-1]}
    return json.loads(p.stdout)


def engine_bench_rows(csv_path, runs, meshes):
    """engine_bench's CSV as the JSON's rows: output relative to runs, input to meshes."""
    inputs = {}
    with open(os.path.join(meshes, "MANIFEST.tsv")) as f:
        for row in csv.DictReader(f, delimiter="\t"):
            inputs.setdefault(os.path.basename(row["file"]).split(".")[0], row["file"])
    rows = []
    with open(csv_path) as f:
        for r in csv.DictReader(f):
            rows.append({"tool": ("meshsimp-" if r["tool"] in OUR_PRESETS else "") + r["tool"], "mesh": r["mesh"],
                         "target_pct": r["pct"], "status": r["status"], "input": inputs.get(r["mesh"], r["mesh"]),
                         "output": "%s_%s_%s.ply" % (r["mesh"], r["pct"], r["tool"])})
    return rows


def previous_tables(md):
    """An earlier AUDIT.md: its date and, per section (manifold, non-manifold), its meshes and its own table rows."""
    text = open(md).read()
    date = re.search(r" on (\d{4}-\d{2}-\d{2})", text)
    sections = {}
    for part in re.split(r"^### ", text, flags=re.M)[1:]:
        head = part.splitlines()[0]
        key = "non-manifold" if head.startswith("Outputs of non-manifold") else "manifold" if head.startswith("Outputs of manifold") else None
        if key:
            meshes = re.search(r"\((.*)\)", head)
            lines = part.splitlines()
            first = next((n for n, l in enumerate(lines) if l.startswith("| tool ")), len(lines))
            table = [l for l in lines[first + 2:] if l.startswith("|")] and lines[first + 2:]
            table = table[:next((n for n, l in enumerate(table) if not l.startswith("|")), len(table))]
            # The section's first table only; an earlier file's previous rows are not carried twice.
            rows = [l for l in table if not re.match(r"\| [^|]*\(\d{4}-", l)]
            sections[key] = (meshes.group(1) if meshes else "", rows)
    return (date.group(1) if date else os.path.basename(md)), sections


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", help="benchmark JSON with rows (tool, mesh, target_pct, input, output), "
                    "or bench/engine_bench.py's CSV (with --runs)")
    ap.add_argument("--meshes", default=os.path.join(ROOT, "..", "shared", "meshes"), help="root of the inputs")
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "meshsimp"))
    ap.add_argument("--md", default=os.path.join(ROOT, "docs", "AUDIT.md"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--bench", default=BENCH, help="folder the rows' output paths are relative to")
    ap.add_argument("--runs", default=os.path.join(BENCH, "out", "engine_bench", "runs"),
                    help="for a CSV: engine_bench's folder of outputs (its --work's runs/)")
    ap.add_argument("--previous", help="an earlier AUDIT.md whose rows (meshsimp's, and tools not in this run) "
                    "are kept beside the new ones")
    ap.add_argument("--note", help="a sentence for the header (where the outputs came from)")
    ap.add_argument("--findings", help="a paragraph after the non-manifold inputs' tables (what the counts show)")
    ap.add_argument("--reuse", action="store_true", help="reuse the *.audit.json of an earlier run (only rewrite the table)")
    a = ap.parse_args(argv)

    previous = previous_tables(a.previous) if a.previous else None
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip() or "unknown"
    if a.results.endswith(".csv"):
        rows, base, command = engine_bench_rows(a.results, a.runs, a.meshes), a.runs, "%s --runs %s" % (
            os.path.relpath(a.results, ROOT), os.path.relpath(a.runs, ROOT))
    else:
        with open(a.results) as f:
            data = json.load(f)
        rows, base, command = data["rows"] if isinstance(data, dict) else data, a.bench, os.path.relpath(a.results, ROOT)
    if a.previous:
        command += " --previous %s" % os.path.relpath(a.previous, ROOT)
    command += "".join(" --%s ..." % k for k in ("note", "findings") if getattr(a, k))
    rows = [r for r in rows if r.get("status") == "ok" and r.get("output")]
    todo = []
    for r in rows:
        out = os.path.join(base, r["output"])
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

    def table(subset, section):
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
            for k in COUNTS:  # null: not counted (self-intersections of a single face)
                t[k] += c.get(k) or 0
                t[k + "_outputs"] += (c.get(k) or 0) > 0
        out = ["| tool | outputs | clean | non-manifold edges | non-manifold vertices | inconsistent edges | "
               "flipped faces | self-intersecting pairs | degenerate faces | duplicate faces | unreadable |",
               "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for tool, t in per_tool.items():
            cells = ["%d (%d)" % (t[k], t[k + "_outputs"]) for k in COUNTS[:7]]
            out.append("| %s | %d | %d | %s | %d |" % (tool, t["outputs"], t["clean"], " | ".join(cells), t["errors"]))
        if previous and section in previous[1]:
            # The earlier run's rows of meshsimp and of tools this run does not have, marked with its date.
            for row in previous[1][section][1]:
                tool = row.split("|")[1].strip()
                if tool.startswith("meshsimp") or tool not in per_tool:
                    out.append(row.replace("| %s |" % tool, "| %s (%s) |" % (tool, previous[0]), 1))
        return out

    def kept(subset, keys):
        """Per tool: the inputs' counts summed over its outputs beside the outputs'."""
        per_tool = collections.OrderedDict()
        for res in sorted(subset, key=lambda x: x["tool"]):
            c, i = res["check"], input_check[res["mesh"]]
            if "error" in c or "error" in i:
                continue
            t = per_tool.setdefault(res["tool"], collections.Counter())
            t["outputs"] += 1
            for k in keys:
                cin, cout = i.get(k) or 0, c.get(k) or 0
                t[k + "_in"] += cin
                t[k + "_out"] += cout
                t[k + "_more"] += cout > cin
                t[k + "_none"] += cout == 0
        names = {"nonmanifold_edges": "non-manifold edges", "nonmanifold_vertices": "non-manifold vertices",
                 "inconsistent_edges": "inconsistent edges", "self_intersecting_pairs": "self-intersecting pairs"}
        out = ["| tool | outputs | " + " | ".join("%s: inputs -> outputs | with none | with more than the input" % names[k]
                                                  for k in keys) + " |", "|---|---:|" + "---:|---:|---:|" * len(keys)]
        for tool, t in per_tool.items():
            out.append("| %s | %d | " % (tool, t["outputs"]) + " | ".join(
                "%d -> %d | %d | %d" % (t[k + "_in"], t[k + "_out"], t[k + "_none"], t[k + "_more"]) for k in keys) + " |")
        return out

    def previous_note(section):
        if not previous or section not in previous[1]:
            return []
        absent = sorted({row.split("|")[1].strip() for row in previous[1][section][1]} - {r["tool"] for r in results})
        absent = [t for t in absent if not t.startswith("meshsimp")]
        return ["", "Rows marked (%s) are that run's (`meshsimp` then%s), on its meshes (%s) and targets: compare "
                "counts per output, not totals." % (previous[0], ", and %s, which this run has no outputs of" %
                                                    ", ".join(absent) if absent else "", previous[1][section][0])]

    nonmanifold = sorted(set(input_check) - manifold)
    lines = ["# Output audit", "",
             "Generated by `scripts/check/audit_outputs.py %s` on %s at commit %s: `meshsimp check OUTPUT --reference "
             "INPUT` on every" % (command, datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d"), commit),
             "benchmark output (definitions in `audit/mesh_check.h`, [robustness.md](robustness.md#output-audit)).",
             "Each cell: total count over the tool's outputs (number of outputs with at least one in parentheses);",
             "`clean` = outputs with none of the defects; `flipped` is against the input surface." +
             (" " + a.note if a.note else ""), "",
             "### Outputs of manifold inputs (%s)" % ", ".join(sorted(manifold)), ""]
    lines += table([r for r in results if r["mesh"] in manifold], "manifold")
    lines += previous_note("manifold")
    lines += ["", "Self-intersections the outputs have beside their inputs' (summed over the tool's outputs; an output "
              "with more pairs than its input has made some; pairs are counted, not matched):", ""]
    lines += kept([r for r in results if r["mesh"] in manifold], ["self_intersecting_pairs"])
    lines += ["", "### Outputs of non-manifold inputs (%s)" % ", ".join(nonmanifold), "",
              "These inputs have non-manifold edges and vertices of their own (last table). `meshsimp`'s reader welds",
              "coincident vertices, drops duplicate faces and keeps a non-manifold edge or vertex connected: the",
              "copies it makes there (a copy per fan) are twins, which the engine collapses as one vertex and the",
              "writer writes as one, so an output has non-manifold edges where its input had them (until they are",
              "simplified away), and no cut-apart vertices. Before issue 12's repair (5ab3179) the reader cut them",
              "apart by copying corners, which left each output with vertices whose triangles form several fans",
              "(8,154-8,176 non-manifold vertices over 30 outputs per metric in the 2026-12-15 audit).", ""]
    lines += table([r for r in results if r["mesh"] not in manifold], "non-manifold")
    lines += previous_note("non-manifold")
    lines += ["", "What each output keeps of its input's non-manifold and inconsistently oriented edges, non-manifold "
              "vertices and self-intersections (`meshsimp check` on the input and on the output, summed over the "
              "tool's outputs; an output with more than its input has made some):", ""]
    lines += kept([r for r in results if r["mesh"] not in manifold],
                  ["nonmanifold_edges", "nonmanifold_vertices", "inconsistent_edges", "self_intersecting_pairs"])
    if a.findings:
        lines += ["", a.findings]
    lines += ["", "The inputs (`meshsimp check INPUT`):", "",
              "| mesh | non-manifold edges | non-manifold vertices | inconsistent edges | self-intersecting pairs | "
              "degenerate faces | duplicate faces |", "|---|---:|---:|---:|---:|---:|---:|"]
    for mesh in sorted(input_check):
        c = input_check[mesh]
        if "error" in c:
            lines.append("| %s | %s ||||||" % (mesh, c["error"]))
        else:
            lines.append("| %s | %d | %d | %d | %d | %d | %d |" % (
                mesh, c["nonmanifold_edges"], c["nonmanifold_vertices"], c["inconsistent_edges"],
                c["self_intersecting_pairs"], c["degenerate_faces"], c["duplicate_faces"]))
    os.makedirs(os.path.dirname(a.md), exist_ok=True)
    with open(a.md + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(a.md + ".tmp", a.md)
    print("wrote %s and %s" % (a.md, raw), file=sys.stderr)


if __name__ == "__main__":
    main()
