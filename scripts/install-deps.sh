#!/usr/bin/env bash
# Installs every build, test and run dependency of hjzones from Debian 12 packages.
# Idempotent and non-interactive; uses sudo when not run as root.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config clang-format ccache
  clang libclang-rt-14-dev libomp-dev
  libhdf5-dev hdf5-tools zlib1g-dev libcli11-dev libtomlplusplus-dev libfmt-dev libcairo2-dev
  libgtest-dev libgmock-dev libbenchmark-dev libnlopt-cxx-dev libpugixml-dev
  nlohmann-json3-dev libopenmpi-dev openmpi-bin
  python3 python3-dev python3-venv python3-numpy python3-h5py python3-pytest pybind11-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: installed ${missing[*]}"
