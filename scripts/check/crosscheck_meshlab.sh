#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Cross-check `meshsimp measure` against MeshLab's "Hausdorff Distance" filter
# (meshlabserver, MeshLab 2020.09) with Metro's sample composition, on bunny,
# horse, fandisk and dragon_vrip_res3 (../shared/meshes) simplified by
# `meshsimp simplify` to 10%, 2% and 1% of their vertices; max, mean and RMS
# of both directions must agree within 1%. All the work is in
# scripts/check/crosscheck_meshlab.py (see its --help; docs/measure.md).
#
#   scripts/check/crosscheck_meshlab.sh [BUILD_DIR]      (default: build)
#
# Output: a Markdown table on stdout and in bench/out/crosscheck/table.md.
# Exit 1 if a value differs by more than 1%, 77 if MeshLab or xvfb-run is missing.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build}
exec python3 "$here/crosscheck_meshlab.py" --build "$build"
