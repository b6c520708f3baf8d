#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Reading at scale (issue 16): the streaming partitioner's read speed, the
# in-core reader against OpenMesh's own reader, and `meshsimp info` in core
# vs streamed, on the inputs bench/make_large_inputs.sh makes (dragon Loop
# x1 3.5M, x2 14M, x2 tiled 3x3 125M triangles). Wall, CPU (user+sys) and
# peak RSS from /usr/bin/time -v; the partitioner's per-pass CPU seconds from
# its --report. Prints a Markdown table (docs/RESULTS-pipeline.md "Reading at
# scale" holds one run).
#   bench/io_bench.sh [SCRATCH=/tmp/meshsimp-bench] [--huge]   (--huge: the 125M input too)
# Needs the build's meshsimp (MESHSIMP=...), the inputs in SCRATCH, and for
# the OpenMesh column a C++ compiler and OpenMesh's headers.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
meshsimp="${MESHSIMP:-$root/build/meshsimp}"
scratch="${1:-/tmp/meshsimp-bench}"
huge="${2:-}"
work="$scratch/io_bench"
mkdir -p "$work"
inputs=("$scratch/dragon_s1.ply" "$scratch/dragon_s2.ply")
[ "$huge" = "--huge" ] && inputs+=("$scratch/dragon_s2_3x3.ply")
for f in "${inputs[@]}"; do
  [ -s "$f" ] || { echo "io_bench: $f missing: run bench/make_large_inputs.sh $scratch${huge:+ --huge}" >&2; exit 1; }
done

# OpenMesh's own reader, for the comparison the issue asks for.
openmesh_read="$work/openmesh_read"
if [ ! -x "$openmesh_read" ]; then
  cat > "$work/openmesh_read.cpp" <<'EOF'
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <cstdio>
struct Traits : OpenMesh::DefaultTraits { typedef OpenMesh::Vec3d Point; };
int main(int, char** argv) {
  OpenMesh::TriMesh_ArrayKernelT<Traits> mesh;
  if (!OpenMesh::IO::read_mesh(mesh, argv[1])) return 1;
  std::printf("%zu vertices %zu faces\n", mesh.n_vertices(), mesh.n_faces());
}
EOF
  c++ -O2 -std=c++17 "$work/openmesh_read.cpp" -o "$openmesh_read" -lOpenMeshCore
fi

# run LABEL CMD...: one row: wall, CPU, peak RSS.
run() {
  local label="$1"
  shift
  /usr/bin/time -v -o "$work/time.txt" "$@" > "$work/stdout.txt" 2> "$work/stderr.txt" || {
    echo "io_bench: $label failed: $(tail -1 "$work/stderr.txt")" >&2
    return 1
  }
  local wall user sys rss
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$work/time.txt" |
    awk -F: '{ s = 0; for (i = 1; i <= NF; ++i) s = s * 60 + $i; print s }')
  user=$(sed -n 's/.*User time (seconds): //p' "$work/time.txt")
  sys=$(sed -n 's/.*System time (seconds): //p' "$work/time.txt")
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$work/time.txt")
  printf '| %s | %s | %s | %d |\n' "$label" "$wall" "$(awk -v u="$user" -v s="$sys" 'BEGIN { print u + s }')" \
    "$((rss / 1024))"
}

echo "\`bench/io_bench.sh\`, $(nproc) cores ($(lscpu | sed -n 's/^Model name: *//p' | head -1)), $(date -u +%Y-%m-%dT%H:%MZ),"
echo "commit $(git -C "$root" rev-parse --short HEAD), load before: $(cut -d' ' -f1-3 /proc/loadavg)."
echo
echo "| run | wall s | CPU s | peak RSS MB |"
echo "|---|---:|---:|---:|"
for f in "${inputs[@]}"; do
  name="$(basename "$f" .ply)"
  mb=$(( $(stat -L -c %s "$f") / 1000000 ))
  rm -rf "$work/job"
  run "$name ($mb MB): job partition" "$meshsimp" job partition "$f" "$work/job" --ratio 0.01 -q \
    --report "$work/partition_$name.json" --overwrite
  python3 - "$work/partition_$name.json" "$mb" <<'EOF'
import json, sys
p = json.load(open(sys.argv[1]))["partition"]
c, mb = p["cpu_seconds"], float(sys.argv[2])
print("|   passes: read %.2f s CPU (%.0f MB/s), tree %.2f, assign %.2f, regions %.2f; %d regions | | | |"
      % (c["read"], mb / max(c["read"], 1e-9), c["tree"], c["assign"], c["regions"], p["regions"]))
EOF
  rm -rf "$work/job"
  run "$name: meshsimp info (streamed)" "$meshsimp" info --stream --json "$f"
  cp "$work/stdout.txt" "$work/info_stream_$name.json"
  if [ "$name" != dragon_s2_3x3 ]; then
    run "$name: OpenMesh read_mesh" "$openmesh_read" "$f"
    run "$name: meshsimp info --in-core" "$meshsimp" info --in-core --json "$f"
    cp "$work/stdout.txt" "$work/info_core_$name.json"
  fi
done
