#!/usr/bin/env bash
# Cross-check `meshsimp measure` against MeshLab's "Hausdorff Distance" filter
# (meshlabserver, MeshLab 2020.09) on original / MeshLab-simplified pairs.
#
#   scripts/check/crosscheck_meshlab.sh [BUILD_DIR]      (default: build)
#
# For each model: MeshLab prepares A (unreferenced vertices removed, scaled to
# a 1000-unit bbox side so its %f log lines keep enough digits), simplifies it
# with its own quadric edge collapse into B, then both tools measure A->B and
# B->A on the same two files. Sampling is matched: meshsimp samples all
# vertices plus (S - V)/2 edge and (S - V)/2 face samples per direction; MeshLab
# samples all vertices plus SampleNum edge and SampleNum face samples, so
# SampleNum = (S - V)/2 per direction. MaxDist is set far above every distance
# (MeshLab drops samples beyond it). max, mean and RMS must agree within 2%.
#
# Output: a table on stdout, the same as Markdown in bench/out/crosscheck/table.md,
# all intermediate files in bench/out/crosscheck/. Exit 1 if a value differs by
# more than 2%, 2 if a tool is missing.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build}
meshsimp=$build/meshsimp
out=$root/bench/out/crosscheck
shared=$root/../shared/meshes
tolerance=2.0

for tool in meshlabserver xvfb-run python3; do
  command -v "$tool" >/dev/null || { echo "crosscheck: $tool not found (bench/install-peers.sh installs it)" >&2; exit 2; }
done
[ -x "$meshsimp" ] || { echo "crosscheck: $meshsimp not built" >&2; exit 2; }
mkdir -p "$out"

meshlab() {  # meshlab LOG ARGS...: meshlabserver without a display, its chatter in LOG.out
  local log=$1; shift
  if ! xvfb-run -a meshlabserver "$@" -l "$log" >"$log.out" 2>&1; then
    echo "crosscheck: meshlabserver failed, see $log.out" >&2
    exit 2
  fi
}

# name  source  target-faces
models=()
models+=("bunny $root/data/bun_zipper.ply.gz 3500")
if [ -f "$shared/scans/horse.off" ]; then
  models+=("horse $shared/scans/horse.off 4000")
else
  echo "crosscheck: $shared/scans/horse.off not present, skipping horse" >&2
fi
models+=("fandisk $root/tests/data/fandisk.off 1300")

rows=$out/rows.tsv
: >"$rows"
for entry in "${models[@]}"; do
  read -r name source target <<<"$entry"
  echo "== $name" >&2
  input=$source
  if [[ $source == *.gz ]]; then
    base=${source%.gz}
    input=$out/${name}_input.${base##*.}
    gzip -dc "$source" >"$input"
  fi
  a=$out/${name}_orig.ply
  b=$out/${name}_mlqec.ply
  meshlab "$out/${name}_prep.log" -i "$input" -o "$a" -s "$here/meshlab/prep.mlx"
  sed "s/@TARGET_FACES@/$target/" "$root/bench/meshlab/qec.mlx" >"$out/${name}_qec.mlx"
  meshlab "$out/${name}_qec.log" -i "$a" -o "$b" -s "$out/${name}_qec.mlx"

  # meshsimp: default budget S = 10 x the larger face count, both directions.
  t0=$(date +%s%N)
  "$meshsimp" measure -q --json "$a" "$b" >"$out/${name}_meshsimp.json"
  t1=$(date +%s%N)
  "$meshsimp" info -q --json "$a" >"$out/${name}_orig_info.json"
  "$meshsimp" info -q --json "$b" >"$out/${name}_mlqec_info.json"
  read -r samples va vb <<<"$(python3 - "$out/${name}_meshsimp.json" "$out/${name}_orig_info.json" \
    "$out/${name}_mlqec_info.json" <<'PY'
import json, sys
m, a, b = (json.load(open(p)) for p in sys.argv[1:4])
print(m["forward"]["samples"], a["vertices"], b["vertices"])
PY
)"
  nfwd=$(( (samples - va) / 2 ))
  nbwd=$(( (samples - vb) / 2 ))
  sed -e "s/@NFWD@/$nfwd/" -e "s/@NBWD@/$nbwd/" -e "s/@MAXDIST@/100000/g" "$here/meshlab/hausdorff.mlx" \
    >"$out/${name}_hausdorff.mlx"
  t2=$(date +%s%N)
  meshlab "$out/${name}_hausdorff.log" -i "$a" -i "$b" -s "$out/${name}_hausdorff.mlx"
  t3=$(date +%s%N)
  python3 - "$name" "$out/${name}_meshsimp.json" "$out/${name}_hausdorff.log" "$a" "$b" \
    "$(( (t1 - t0) / 1000000 ))" "$(( (t3 - t2) / 1000000 ))" "$va" "$vb" >>"$rows" <<'PY'
import json, os, re, sys
name, ours_path, log_path, a, b, t_ours, t_ml, va, vb = sys.argv[1:10]
ours = json.load(open(ours_path))
text = open(log_path).read()
# Each run logs "Sampled N pts (rng: 0) on X searched closest on Y" then
# "min : .. max .. mean : .. RMS : .." (absolute), then the same relative to
# the bbox diagonal. meshlabserver repeats the first block; key by direction.
pattern = re.compile(r"Sampled (\d+) pts \(rng: \d+\) on (\S+) searched closest on (\S+)\s*\n\s*"
                     r"min : ([-\d.eE+]+)\s+max ([-\d.eE+]+)\s+mean : ([-\d.eE+]+)\s+RMS : ([-\d.eE+]+)")
found = {}
for m in pattern.finditer(text):
    found[(os.path.basename(m.group(2)), os.path.basename(m.group(3)))] = (
        int(m.group(1)), float(m.group(5)), float(m.group(6)), float(m.group(7)))
for label, key, side in (("A->B", (os.path.basename(a), os.path.basename(b)), "forward"),
                         ("B->A", (os.path.basename(b), os.path.basename(a)), "backward")):
    if key not in found:
        sys.exit(f"crosscheck: no MeshLab result for {key[0]} -> {key[1]} in {log_path}")
    n, mx, mean, rms = found[key]
    s = ours[side]
    print("\t".join(map(str, [name, label, s["samples"], n, s["max"], mx, s["mean"], mean, s["rms"], rms,
                              ours["bbox_diagonal"], t_ours, t_ml, va if side == "forward" else vb])))
PY
done

python3 - "$rows" "$tolerance" "$out/table.md" <<'PY'
import sys
rows = [line.rstrip("\n").split("\t") for line in open(sys.argv[1]) if line.strip()]
tol = float(sys.argv[2])
def pct(ours, ml):
    ours, ml = float(ours), float(ml)
    return 0.0 if ours == ml else 100.0 * abs(ours - ml) / max(abs(ml), 1e-300)
lines = ["| model | dir | samples ours / MeshLab | max ours | max MeshLab | diff | mean ours | mean MeshLab | diff "
         "| RMS ours | RMS MeshLab | diff | time ours / MeshLab (s) |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
bad = []
for r in rows:
    name, d, ns, nm, mx, mxm, me, mem, rm, rmm, diag, t_ours, t_ml, v = r
    diffs = [pct(mx, mxm), pct(me, mem), pct(rm, rmm)]
    flags = ["" if x <= tol else " **>2%**" for x in diffs]
    if any(x > tol for x in diffs):
        bad.append(f"{name} {d}")
    time = f"{float(t_ours) / 1000:.2f} / {float(t_ml) / 1000:.2f}" if d == "A->B" else "(both directions above)"
    lines.append(f"| {name} | {d} | {ns} / {nm} | {float(mx):.6g} | {float(mxm):.6g} | {diffs[0]:.3f}%{flags[0]} "
                 f"| {float(me):.6g} | {float(mem):.6g} | {diffs[1]:.3f}%{flags[1]} "
                 f"| {float(rm):.6g} | {float(rmm):.6g} | {diffs[2]:.3f}%{flags[2]} | {time} |")
table = "\n".join(lines) + "\n"
open(sys.argv[3], "w").write(table)
print(table, end="")
if bad:
    print(f"\nDISAGREE (> {tol}%): " + ", ".join(bad))
    sys.exit(1)
print(f"\nall max / mean / RMS within {tol}%")
PY
