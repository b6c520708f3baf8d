#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Every source file of ours names its licence (LICENSE) in an SPDX line: the
# first line, or the second after a #! line. Sources: C++ (.h .cpp), CMake
# (CMakeLists.txt, .cmake), scripts (.sh .py and any file starting with #!).
# Usage: spdx.sh DIR   (a git checkout lists its files through git, build
# trees excluded; otherwise every file under DIR). Exit 1: each file named.
set -euo pipefail
dir=${1:?usage: spdx.sh DIR}
cd "$dir"
if git rev-parse --show-toplevel >/dev/null 2>&1 && [ "$(git rev-parse --show-toplevel)" = "$(pwd -P)" ]; then
  list() { git ls-files -z --cached --others --exclude-standard; }
else
  list() { find . -path ./.git -prune -o -path './build*' -prune -o -type f -print0; }
fi
# One awk over every candidate: a file is a source by its name, or by a #!
# first line; its SPDX line is the first line, or the second after #!.
list | xargs -0 -r awk -v dir="$dir" '
  function verdict() {
    if (!source) return
    checked++
    if (!ok) { printf "spdx: %s/%s: no '\''SPDX-License-Identifier: Apache-2.0'\'' line at the top\n", dir, name > "/dev/stderr"; missing++ }
  }
  FNR == 1 {
    if (NR > 1) verdict()
    name = FILENAME; sub(/^\.\//, "", name)
    source = name ~ /(\.h|\.cpp|\.cmake|CMakeLists\.txt|\.sh|\.py)$/ || /^#!/
    shebang = /^#!/; ok = 0
  }
  (FNR == 1 || (FNR == 2 && shebang)) && /^(\/\/|#) SPDX-License-Identifier: Apache-2\.0$/ { ok = 1 }
  END {
    if (NR > 0) verdict()
    if (missing) { printf "spdx: %d of %d source files lack the SPDX line\n", missing, checked > "/dev/stderr"; exit 1 }
    printf "spdx: all %d source files carry the SPDX line\n", checked
  }' || exit 1
