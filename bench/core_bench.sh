#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Core engine benchmark: meshsimp simplify --metric {qem,amqe,smqe} against
# meshoptimizer, CGAL (Garland-Heckbert, Lindstrom-Turk), OpenMesh and MeshLab
# on bunny, horse, fandisk, kitten and dragon_res2 at 10%, 2% and 1% of the
# input vertices. Writes bench/out/core_bench.{csv,json}; then
#   python3 bench/make_results.py     # -> docs/RESULTS.md
#
#   bench/core_bench.sh                      # everything
#   bench/core_bench.sh --quick              # bunny + fandisk at 2%
#   bench/core_bench.sh --tools meshsimp,meshopt --meshes bunny --targets 1
#   MESHSIMP=/path/to/meshsimp bench/core_bench.sh ...
# All options: python3 bench/core_bench.py --help
# Needs ../shared/meshes (skips with a message when absent) and the peers
# (bench/install-peers.sh, bench/peers/build.sh; built here when missing).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if [[ ! -d "${MESHSIMP_MESHES:-$here/../../shared/meshes}" ]]; then
  echo "core_bench: ${MESHSIMP_MESHES:-$here/../../shared/meshes} absent; skipping the benchmark" >&2
  exit 0
fi
"$here/install-peers.sh" >&2
if [[ ! -x "$here/out/peers-build/peer_info" || ! -x "$here/out/peers-build/peer_openmesh" || ! -x "$here/out/peers-build/peer_convert" ]]; then
  "$here/peers/build.sh" >&2
fi
export MESHSIMP="${MESHSIMP:-$here/../build/meshsimp}"
CORE_BENCH_ENTRY=bench/core_bench.sh exec python3 "$here/core_bench.py" "$@"
