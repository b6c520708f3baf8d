#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# run_validator.sh MESHSIMP DATA: meshsimp's .glb and .gltf outputs (a
# textured, coloured two-material square and bun_zipper_res4) pass the
# Khronos glTF validator. Skipped (77) without node or the npm package
# gltf-validator (npm install gltf-validator; NODE_PATH to its node_modules).
set -euo pipefail
bin=$1 data=$2
here=$(cd "$(dirname "$0")" && pwd)
command -v node >/dev/null || { echo "SKIP: no node"; exit 77; }
node -e "require('gltf-validator')" 2>/dev/null || { echo "SKIP: npm package gltf-validator not found (NODE_PATH)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/square.obj" <<'OBJ'
mtllib square.mtl
v 0 0 0 1 0 0
v 1 0 0 0 1 0
v 1 1 0 0 0 1
v 0 1 0 1 1 1
vt 0 0
vt 0.4 0
vt 0.4 0.4
vt 0.6 0.6
vt 1 1
vt 0.6 1
vn 0 0 1
usemtl left
f 1/1/1 2/2/1 3/3/1
usemtl right
f 1/6/1 3/4/1 4/5/1
OBJ
printf 'newmtl left\nKd 1 0 0\nnewmtl right\nKd 0 0 1\n' >"$tmp/square.mtl"
"$bin" simplify "$tmp/square.obj" "$tmp/square.glb" --ratio 1 -q
"$bin" simplify "$tmp/square.obj" "$tmp/square.gltf" --ratio 1 -q
"$bin" simplify "$data/bun_zipper_res4.ply" "$tmp/bunny.glb" --ratio 0.3 -q
node "$here/validate.js" "$tmp/square.glb" "$tmp/square.gltf" "$tmp/bunny.glb"
