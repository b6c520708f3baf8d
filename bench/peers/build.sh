#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Build the peer CLIs into bench/out/peers-build (separate from the product).
#   bench/peers/build.sh            # Release build, 2 jobs
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$here/../out/peers-build"
mkdir -p "$out"
cmake -S "$here" -B "$out" -DCMAKE_BUILD_TYPE=Release >"$out/configure.log" 2>&1 || {
  cat "$out/configure.log" >&2; exit 1; }
cmake --build "$out" -j"${JOBS:-2}"
echo "peers built in $out"
