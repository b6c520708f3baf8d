#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the Debian 12 packages meshsimp needs to build and test. Idempotent:
# apt-get runs only when a package is missing. Needs root (or sudo).
set -euo pipefail
packages=(build-essential cmake pkg-config zlib1g-dev libeigen3-dev
          libopenmesh-dev libembree-dev libtbb-dev libhdf5-dev libgtest-dev
          nlohmann-json3-dev libcli11-dev
          libopenmpi-dev openmpi-bin munge slurmctld slurmd slurm-client)  # cluster runner and its tests (docs/cluster.md)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present" >&2
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install-deps: installing ${missing[*]}" >&2
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
