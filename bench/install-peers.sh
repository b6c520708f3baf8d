#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Install what bench/peers, bench/core_bench.sh and bench/compare need (Debian 12).
# Idempotent: installs only the packages that are missing. The python3-* packages
# are for bench/compare's plots (matplotlib) and renders (VTK under Xvfb); they
# go with Debian's /usr/bin/python3.
set -euo pipefail
pkgs=(build-essential cmake libmeshoptimizer-dev libcgal-dev libgmp-dev libmpfr-dev
      libboost-dev libeigen3-dev libopenmesh-dev meshlab xvfb xauth time python3
      python3-matplotlib python3-numpy python3-vtk9)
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
