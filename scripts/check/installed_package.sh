#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# After `apt-get install ./build/meshsimp_*.deb` (.ci/run): the installed
# files do what README.md says. `meshsimp --version`; the README demo with
# /usr/bin/meshsimp; the README's Python example ("Use it from Python"), run
# as written by /usr/bin/python3 from the installed module, must write the
# demo's mesh and print its Hausdorff and RMS. Run from the repository root.
set -euo pipefail
fail() { echo "FAIL: $*"; exit 1; }
[ "$(command -v meshsimp)" = /usr/bin/meshsimp ] || fail "meshsimp is not /usr/bin/meshsimp: $(command -v meshsimp)"
version=$(sed -n 's/^project(meshsimp VERSION \([0-9.]*\).*/\1/p' CMakeLists.txt)
[ "$(meshsimp --version)" = "meshsimp $version" ] || fail "meshsimp --version: $(meshsimp --version)"
echo "installed: $(meshsimp --version)"
mkdir -p build
meshsimp simplify data/bun_zipper.ply.gz build/bunny-2pct.ply --ratio 0.02 --measure --overwrite -q | tee build/demo.txt
example=build/readme_example.py
awk '/^## Use it from Python/ { section = 1 } section && /^```python$/ { inside = 1; next }
     inside && /^```$/ { exit } inside { print }' README.md > "$example"
[ -s "$example" ] || fail "no python block under 'Use it from Python' in README.md"
rm -f build/bunny-2pct-py.ply
(cd /tmp && /usr/bin/python3 -c "import meshsimp, sys; sys.exit(not meshsimp.__file__.startswith('/usr/lib/'))") ||
  fail "/usr/bin/python3 does not import the installed module"
/usr/bin/python3 -I "$example" | tee build/readme_example.txt  # -I: no PYTHONPATH, not the build tree's module
# The same positions and faces (the command's file also carries the scan's
# confidence and intensity; arrays hold geometry only).
root=$PWD  # expanded before the cd below
(cd /tmp && /usr/bin/python3 -I -c "
import meshsimp, numpy, sys
a, b = meshsimp.read('$root/build/bunny-2pct.ply'), meshsimp.read('$root/build/bunny-2pct-py.ply')
sys.exit(not (numpy.array_equal(a[0], b[0]) and numpy.array_equal(a[1], b[1])))") ||
  fail "the Python example's output differs from the demo's"
want=$(sed -n 's/^  hausdorff \([^ ]*\) (.*  rms \([^ ]*\) (.*/hausdorff \1  rms \2/p' build/demo.txt)
[ -n "$want" ] && grep -qF "$want" build/readme_example.txt || fail "the demo printed '$want'"
echo "PASS: the installed package runs the README demo and its Python example: same mesh, $want"
