#!/usr/bin/env bash
# Installs every Debian package winnav needs (idempotent; run as root). Packages later issues
# need (LibTorch, OpenCV, HDF5, Gloo) are installed now so one setup serves the whole project.
set -euo pipefail
packages=(
  build-essential cmake ccache pkg-config git
  libopenblas0-pthread libtorch-dev libopencv-dev libpng-dev libhdf5-dev libgloo-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev libicu-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-14 libclang-rt-14-dev
  python3 python3-networkx python3-h5py python3-torch chromium
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
