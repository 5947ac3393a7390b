#!/usr/bin/env bash
# Installs everything frfkit needs to build, test and benchmark, from Debian 12 packages.
# Idempotent; run as root (or with sudo). docs/DESIGN.md lists why each one is here.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libfftw3-dev libceres-dev libnlopt-cxx-dev
  nlohmann-json3-dev libcli11-dev libfast-float-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-format clang-tidy ccache
  python3 python3-numpy python3-scipy python3-pandas
  python3-dev pybind11-dev python3-pytest python3-distributed
  parallel
)

# ccache hashes the working directory into the key of a build with debug info (the sanitizer
# stage is RelWithDebInfo) unless hash_dir is off: a fresh clone in another folder would then miss
# every object. The debug info's compilation folder may name the clone that filled the cache.
configure_ccache() {
  if command -v ccache > /dev/null; then ccache --set-config=hash_dir=false; fi
}

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages are installed"
  configure_ccache
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: installed ${missing[*]}"
configure_ccache
