#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs what the fuzzing build (-DMESHSIMP_FUZZ=ON, scripts/check/fuzz.sh) and the
# ThreadSanitizer run (scripts/check/tsan.sh) need beyond scripts/install-deps.sh:
# clang 14 and its compiler-rt (libFuzzer, sanitizer runtimes). Debian 12.
# Idempotent: apt-get runs only when a package is missing.
set -euo pipefail
packages=(clang-14 libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-fuzz-deps: all ${#packages[@]} packages present" >&2
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install-fuzz-deps: installing ${missing[*]}" >&2
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
