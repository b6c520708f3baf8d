#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# peer_meshlab.sh IN OUT TARGET_VERTICES
# MeshLab 2020.09 "Simplification: Quadric Edge Collapse Decimation" through
# meshlabserver under xvfb-run, with bench/meshlab/qec.mlx (TargetFaceNum
# substituted per run). The filter takes a face target, so:
#   run 1: TargetFaceNum = 2*TARGET (closed-mesh Euler estimate);
#   if the output vertex count is off by more than 0.5%, correct the face
#   target by 2*(TARGET - V) and rerun (at most 3 more runs); keep the run
#   whose vertex count is closest to TARGET.
# Environment:
#   PEER_TIME_FILE  if set, receives "seconds peak_rss_kb" of the meshlabserver
#                   process of the kept run only (calibration runs and the
#                   Xvfb server are not counted).
#   PEER_INFO       peer_info binary (default: bench/out/peers-build/peer_info)
# Prints nothing but errors; meshlabserver's log goes to OUT.meshlab.log.
set -uo pipefail
if [[ $# -ne 3 ]]; then echo "usage: $0 IN OUT TARGET_VERTICES" >&2; exit 2; fi
in="$1"; out="$2"; target="$3"
here="$(cd "$(dirname "$0")" && pwd)"
mlx="$here/../meshlab/qec.mlx"
info="${PEER_INFO:-$here/../out/peers-build/peer_info}"
for t in meshlabserver xvfb-run /usr/bin/time; do
  command -v "$t" >/dev/null || { echo "peer_meshlab: $t not found (run bench/install-peers.sh)" >&2; exit 1; }
done
[[ -x "$info" ]] || { echo "peer_meshlab: $info missing (run bench/peers/build.sh)" >&2; exit 1; }
work="$(mktemp -d "${TMPDIR:-/tmp}/peer_meshlab.XXXXXX")"
trap 'rm -rf "$work"' EXIT
ext="${out##*.}"
log="$out.meshlab.log"; : >"$log"

faces=$((2 * target))
best_diff=-1
for attempt in 1 2 3 4; do
  sed "s/@TARGET_FACES@/$faces/" "$mlx" >"$work/qec.mlx"
  res="$work/try$attempt.$ext"
  if ! xvfb-run -a /usr/bin/time -o "$work/time$attempt" -f '%e %M' \
      meshlabserver -i "$in" -o "$res" -s "$work/qec.mlx" >>"$log" 2>&1 || [[ ! -s "$res" ]]; then
    echo "peer_meshlab: meshlabserver failed (see $log)" >&2; exit 1
  fi
  read -r _ v _ < <("$info" "$res") || { echo "peer_meshlab: cannot read $res" >&2; exit 1; }
  diff=$((v > target ? v - target : target - v))
  if ((best_diff < 0 || diff < best_diff)); then
    best_diff=$diff; cp "$res" "$out"
    [[ -n "${PEER_TIME_FILE:-}" ]] && cp "$work/time$attempt" "$PEER_TIME_FILE"
  fi
  # within 0.5% of the target: done
  ((diff * 200 <= target)) && break
  faces=$((faces + 2 * (target - v)))
  ((faces < 4)) && break
done
exit 0
