#!/usr/bin/env bash
# Shared by demo.sh and test.sh: install the Debian packages POSH needs (only the missing ones,
# apt-get update only if something is missing), then configure and build in build/.
set -euo pipefail

POSH_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
POSH_BUILD="${POSH_BUILD:-$POSH_ROOT/build}"

POSH_PACKAGES=(
  build-essential cmake pkg-config
  libompl-dev libeigen3-dev libfcl-dev libsuitesparse-dev libboost-dev
  libboost-program-options-dev libboost-serialization-dev libboost-filesystem-dev
  libboost-system-dev
  libyaml-cpp-dev libgtest-dev libgmock-dev libbenchmark-dev
  ompl-demos  # ompl_benchmark_statistics, to turn posh bench --ompl-log into a database
  # The Python module posh (python/) and its tests, campaigns on Dask and the plotting demo.
  pybind11-dev python3-dev python3-numpy python3-pytest python3-distributed python3-matplotlib
)

posh_install_packages() {
  local missing=()
  local p
  for p in "${POSH_PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if [ "${#missing[@]}" -eq 0 ]; then
    return 0
  fi
  echo "== Installing missing packages: ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

posh_build() {
  local jobs
  jobs="$(nproc 2>/dev/null || echo 2)"
  echo "== Configuring and building in $POSH_BUILD ($jobs jobs)"
  cmake -S "$POSH_ROOT" -B "$POSH_BUILD" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
  cmake --build "$POSH_BUILD" -j "$jobs"
}
