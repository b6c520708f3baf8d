#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Makes the pipeline benchmark's large inputs from the real dragon_vrip scan
# (871k triangles) under a scratch directory on local disk (never committed):
#   dragon_s1.ply        1 round of 1:4 Loop subdivision   ~3.5M triangles,  66 MB
#   dragon_s2.ply        2 rounds                          ~14M triangles,  265 MB
#   dragon_s2_2x2.ply    (--tiled) 2x2 tiling of dragon_s2 ~56M triangles,  1.1 GB
#   dragon_s2_3x3.ply    (--huge)  3x3 tiling of dragon_s2 ~125M triangles, 2.4 GB
# Binary little-endian PLY with float coordinates. Before each file the free
# space is checked (the file's size plus 10%); a tool built elsewhere can be
# named by LOOP_SUBDIVIDE (otherwise built in ../build, MESHSIMP_BUILD_BENCH_TOOLS).
# Usage: bench/make_large_inputs.sh [SCRATCH=/tmp/meshsimp-bench] [--tiled|--huge]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
scratch="${1:-/tmp/meshsimp-bench}"
tiled="${2:-}"
src="${MESHSIMP_DRAGON:-$here/../../shared/meshes/scans/dragon_vrip.ply.gz}"  # ../shared beside the repo
mkdir -p "$scratch"
tool="${LOOP_SUBDIVIDE:-}"
if [ -z "$tool" ]; then
  # The subdivision tool: an optional CMake target (MESHSIMP_BUILD_BENCH_TOOLS).
  build="$here/../build"
  cmake -S "$here/.." -B "$build" -DMESHSIMP_BUILD_BENCH_TOOLS=ON >/dev/null
  cmake --build "$build" --target loop_subdivide >/dev/null
  tool="$build/loop_subdivide"
fi
# make OUT MEGABYTES ARGS...: runs the tool unless OUT exists, if the disk has room.
make_input() {
  local out="$1" mb="$2"
  shift 2
  [ -s "$out" ] && return 0
  local free_mb
  free_mb=$(df -Pm "$scratch" | awk 'NR == 2 { print $4 }')
  if [ "$free_mb" -lt $((mb + mb / 10)) ]; then
    echo "make_large_inputs: $out needs ~$mb MB, $scratch has $free_mb MB free: give another SCRATCH" >&2
    exit 1
  fi
  "$tool" "$@" "$out.tmp"
  mv "$out.tmp" "$out"
}
make_input "$scratch/dragon_s1.ply" 70 "$src" --loop 1
make_input "$scratch/dragon_s2.ply" 270 "$scratch/dragon_s1.ply" --loop 1
if [ "$tiled" = "--tiled" ]; then
  make_input "$scratch/dragon_s2_2x2.ply" 1100 "$scratch/dragon_s2.ply" --tile 2x2
fi
if [ "$tiled" = "--huge" ]; then
  make_input "$scratch/dragon_s2_3x3.ply" 2400 "$scratch/dragon_s2.ply" --tile 3x3
fi
ls -l "$scratch"/*.ply
