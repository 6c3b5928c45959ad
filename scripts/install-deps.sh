#!/usr/bin/env bash
# Installs the Debian 12 packages gerosim builds with (run as root). Skips apt when all present.
set -euo pipefail
packages=(
  g++ cmake make git pkg-config
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev libeigen3-dev libsundials-dev
  libcli11-dev libtomlplusplus-dev libfmt-dev nlohmann-json3-dev libdxflib-dev libssl-dev
  libsqlite3-dev zlib1g-dev libopenmpi-dev openmpi-bin libnlopt-dev libnlopt-cxx-dev
  libocct-data-exchange-dev libocct-modeling-algorithms-dev libocct-modeling-data-dev libocct-foundation-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-dev pybind11-dev python3-numpy python3-pytest python3-matplotlib
  clang libclang-rt-14-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}" >&2
  if [[ $(id -u) -ne 0 ]]; then
    echo "install-deps: these Debian packages are missing; run as root or: sudo apt-get install ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
