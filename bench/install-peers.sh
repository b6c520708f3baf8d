#!/usr/bin/env bash
# Install what bench/peers and bench/core_bench.sh need (Debian 12). Idempotent:
# installs only the packages that are missing.
set -euo pipefail
pkgs=(build-essential cmake libmeshoptimizer-dev libcgal-dev libgmp-dev libmpfr-dev
      libboost-dev libeigen3-dev libopenmesh-dev meshlab xvfb xauth time python3)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO=sudo
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "all peer packages present"
fi
