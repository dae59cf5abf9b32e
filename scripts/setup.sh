#!/usr/bin/env bash
# Installs the Debian packages nhtrack needs (only those missing), then configures and builds
# it in Release under build/. Run as root on Debian 12. Extra CMake arguments are passed on.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake g++ make
  libeigen3-dev libboost-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  googletest libgtest-dev libbenchmark-dev
  libmujoco-dev libqhull-dev libgl-dev
  gnuplot-nox
  python3 python3-numpy python3-scipy
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

build=${NHTRACK_BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$build" -j"$(nproc)"
