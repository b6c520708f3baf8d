#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# ctest install.cxx_consumer: `cmake --install` the build into a scratch
# prefix, then build tests/consumer against it with nothing but
# find_package(meshsimp CONFIG REQUIRED) and meshsimp::meshsimp, and check the
# program's output (bytes, distance) against the installed `meshsimp simplify`.
# Usage: run_consumer_test.sh CMAKE BUILD_DIR DATA_DIR
set -euo pipefail
cmake=$1 build=$2 data=$3
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/meshsimp_consumer.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$cmake" --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install"; }
for f in bin/meshsimp include/meshsimp/meshsimp.h include/meshsimp/errors.h; do
  [ -e "$tmp/prefix/$f" ] || fail "$f not installed"
done
for f in meshsimpConfig.cmake meshsimpConfigVersion.cmake meshsimpTargets.cmake; do
  [ -n "$(find "$tmp/prefix" -name "$f")" ] || fail "no $f installed"
done
# Only the scratch prefix: the build tree is not on any search path.
"$cmake" -S "$here" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release \
  >"$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; fail "configure the consumer"; }
"$cmake" --build "$tmp/consumer" >"$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; fail "build the consumer"; }
example=$tmp/consumer/simplify_example
ldd "$example" >"$tmp/ldd.txt"
grep -q "$tmp/prefix/.*libmeshsimp.so" "$tmp/ldd.txt" || { cat "$tmp/ldd.txt"; fail "not linked to the installed libmeshsimp.so"; }

input=$data/bun_zipper_res4.ply
# OFF: the command carries the input's confidence and intensity into a PLY, the
# library's arrays hold positions and faces only.
"$example" "$input" "$tmp/lib.off" >"$tmp/lib.txt" || fail "simplify_example exit $?"
cat "$tmp/lib.txt"
"$tmp/prefix/bin/meshsimp" simplify "$input" "$tmp/cli.off" --ratio 0.1 --measure -q >"$tmp/cli.txt" || fail "meshsimp exit $?"
cmp "$tmp/lib.off" "$tmp/cli.off" || fail "the library's output differs from the command's"
want=$(sed -n 's/^  hausdorff \([^ ]*\) (.*  rms \([^ ]*\) (.*/hausdorff \1 rms \2/p' "$tmp/cli.txt")
[ -n "$want" ] && grep -qF "$want" "$tmp/lib.txt" || fail "the command printed '$want'"
# A bad input: the typed exception with the reader's message naming the file.
set +e
"$example" "$data/defects/nan_coordinate.obj" "$tmp/bad.ply" 2>"$tmp/bad.txt"
rc=$?
set -e
[ "$rc" = 3 ] && grep -q "nan_coordinate.obj" "$tmp/bad.txt" || { cat "$tmp/bad.txt"; fail "bad input: exit $rc"; }
echo "PASS: the installed package builds a consumer whose output is the command's"
