#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Makes the pipeline benchmark's large inputs from the real dragon_vrip scan
# (871k triangles) under a scratch directory (never committed):
#   dragon_s1.ply        1 round of 1:4 Loop subdivision   ~3.5M triangles
#   dragon_s2.ply        2 rounds                          ~14M triangles
#   dragon_s2_2x2.ply    (--tiled) 2x2 tiling of dragon_s2 ~56M triangles
# Binary little-endian PLY with float coordinates.
# Usage: bench/make_large_inputs.sh [SCRATCH=/tmp/meshsimp-bench] [--tiled]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
scratch="${1:-/tmp/meshsimp-bench}"
tiled="${2:-}"
src="${MESHSIMP_DRAGON:-$here/../../shared/meshes/scans/dragon_vrip.ply.gz}"  # ../shared beside the repo
mkdir -p "$scratch"
# The subdivision tool: an optional CMake target (MESHSIMP_BUILD_BENCH_TOOLS).
build="$here/../build"
cmake -S "$here/.." -B "$build" -DMESHSIMP_BUILD_BENCH_TOOLS=ON >/dev/null
cmake --build "$build" --target loop_subdivide >/dev/null
tool="$build/loop_subdivide"
[ -s "$scratch/dragon_s1.ply" ] || "$tool" "$src" "$scratch/dragon_s1.ply" --loop 1
[ -s "$scratch/dragon_s2.ply" ] || "$tool" "$scratch/dragon_s1.ply" "$scratch/dragon_s2.ply" --loop 1
if [ "$tiled" = "--tiled" ]; then
  [ -s "$scratch/dragon_s2_2x2.ply" ] || "$tool" "$scratch/dragon_s2.ply" "$scratch/dragon_s2_2x2.ply" --tile 2x2
fi
ls -l "$scratch"/*.ply
