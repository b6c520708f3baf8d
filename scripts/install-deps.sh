#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the Debian 12 packages meshsimp needs to build, run the README demo
# and the test suite, and the Python module. Idempotent: apt-get runs only
# when a package is missing. Needs root (or sudo).
#   --with-slurm  also munge and the Slurm daemons, for the real-Slurm test
#                 (tests/slurm/run_slurm_test.sh --sbatch; .ci/run passes it).
#                 Not by default: on a machine with systemd, Debian starts
#                 their daemons as services when they are installed.
set -euo pipefail
packages=(build-essential cmake pkg-config zlib1g-dev libeigen3-dev
          libopenmesh-dev libembree-dev libtbb-dev libhdf5-dev libgtest-dev
          nlohmann-json3-dev libcli11-dev
          libtinygltf-dev                                               # glTF 2.0 output (docs/attributes.md)
          libopenmpi-dev openmpi-bin                                    # cluster runner (docs/cluster.md)
          python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest python3-venv)  # Python module (docs/api.md)
for arg in "$@"; do
  case "$arg" in
    --with-slurm) packages+=(munge slurmctld slurmd slurm-client) ;;
    -h | --help) sed -n '3,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "install-deps: unknown option '$arg' (try --help)" >&2; exit 2 ;;
  esac
done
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
