#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# ctest python.pip_install: `pip install --no-build-isolation --no-index .`
# into a scratch venv (Debian's interpreter refuses installs outside one,
# PEP 668), through python/build_backend.py reusing the suite's build
# directory; the installed module then simplifies as the one in the build.
# Usage: pip_install_test.sh PYTHON BUILD_DIR SOURCE_DIR
set -euo pipefail
python=$1 build=$2 source=$3
tmp=$(mktemp -d "${TMPDIR:-/tmp}/meshsimp_pip.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
"$python" -m venv --system-site-packages "$tmp/venv"
"$tmp/venv/bin/pip" install -q --no-build-isolation --no-index --config-settings build-dir="$build" "$source"
cd "$tmp"  # not the source tree: the import must find the installed package
"$tmp/venv/bin/python" - "$source/tests/data/fandisk.off" "$tmp/venv" <<'PY'
import sys
import meshsimp
assert meshsimp.__file__.startswith(sys.argv[2]), meshsimp.__file__
V, F, _ = meshsimp.read(sys.argv[1])
V2, F2, report = meshsimp.simplify(V, F, faces=500)
assert report["output"]["faces"] == len(F2) == 500, report["output"]
print("installed", meshsimp.__file__, meshsimp.__version__, "fandisk ->", len(F2), "faces")
PY
