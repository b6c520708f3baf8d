#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Speed targets of the core engine: the full Stanford dragon (dragon_vrip,
# 871,414 triangles) to 1% of its vertices with amqe (target <= 2 min) and
# smqe (target <= 5 min) on this machine. Writes bench/out/speed.md, which
# bench/make_results.py folds into docs/RESULTS.md.
#   bench/speed_bench.sh [METRIC ...]      (default: amqe smqe)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
meshsimp="${MESHSIMP:-$root/build/meshsimp}"
input="${DRAGON:-$root/../shared/meshes/scans/dragon_vrip.ply.gz}"
out="$here/out/speed"
mkdir -p "$out"
if [ ! -f "$input" ]; then
  echo "speed_bench: $input not found (needs ../shared/meshes); skipping" >&2
  exit 0
fi
metrics=("$@")
[ ${#metrics[@]} -gt 0 ] || metrics=(amqe smqe)
declare -A limit=([qem]=- [amqe]=120 [smqe]=300)
{
  echo "## Speed: full dragon to 1%"
  echo
  echo "\`bench/speed_bench.sh\` on $(nproc) cores ($(lscpu | sed -n 's/^Model name: *//p' | head -1)), $(date -u +%Y-%m-%dT%H:%MZ), $("$meshsimp" --version)."
  echo "Input \`scans/dragon_vrip.ply.gz\` (437,645 vertices, 871,414 triangles) to 1% of its vertices, default threads."
  echo "Time = wall seconds of the whole command (reading the .gz, simplifying, writing); CPU = user+system seconds."
  echo "Load average before the run is shown: other work on the machine inflates wall time."
  echo
  echo "| metric | wall s | CPU s | peak RSS MB | target s | met | load before | two-sided RMS | Hausdorff |"
  echo "|---|---:|---:|---:|---:|---|---|---:|---:|"
} > "$out/speed.md.tmp"
for metric in "${metrics[@]}"; do
  load="$(cut -d' ' -f1-3 /proc/loadavg)"
  result="$out/dragon_${metric}.ply"
  /usr/bin/time -f '%e %U %S %M' -o "$out/time_${metric}.txt" \
    "$meshsimp" simplify "$input" "$result" --ratio 0.01 --metric "$metric" --quiet --overwrite \
    --report "$out/report_${metric}.json"
  read -r wall user sys rss < "$out/time_${metric}.txt"
  "$meshsimp" measure "$input" "$result" --json --quiet > "$out/measure_${metric}.json"
  read -r rms haus < <(python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d['relative']['rms']*100, d['relative']['hausdorff']*100)" "$out/measure_${metric}.json")
  cpu=$(python3 -c "print(round($user + $sys, 1))")
  target=${limit[$metric]}
  met="-"
  [ "$target" != "-" ] && met=$(python3 -c "print('yes' if $wall <= $target else 'NO')")
  printf '| %s | %.1f | %s | %.0f | %s | %s | %s | %.4f%% | %.4f%% |\n' "$metric" "$wall" "$cpu" \
    "$(python3 -c "print($rss/1024)")" "$target" "$met" "$load" "$rms" "$haus" >> "$out/speed.md.tmp"
  echo "speed_bench: $metric: ${wall} s wall, ${cpu} s CPU, RMS ${rms}%, Hausdorff ${haus}%" >&2
done
echo >> "$out/speed.md.tmp"
echo "Rerun: \`bench/speed_bench.sh && python3 bench/make_results.py\`." >> "$out/speed.md.tmp"
mv "$out/speed.md.tmp" "$here/out/speed.md"
