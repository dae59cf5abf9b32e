#!/usr/bin/env bash
# Installs the Debian packages nhtrack needs (only those missing), then configures and builds
# it in Release under build/. Run as root on Debian 12. Extra CMake arguments are passed on.
#   --cli   build only the nhtrack command (about a third of the full build); without it,
#           everything (library, command, tests, examples) is built.
#   --list-packages   print the packages a full set-up installs, one per line, and stop
#           (scripts/check_tools.sh checks the commands the tests ran against this list)
set -euo pipefail
cd "$(dirname "$0")/.."
target=()
list_only=0
if [ "${1:-}" = "--cli" ]; then
  target=(--target nhtrack_cli)
  shift
elif [ "${1:-}" = "--list-packages" ]; then
  list_only=1
  shift
fi

packages=(
  cmake g++ make ninja-build
  libeigen3-dev libboost-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libginac-dev libmuparser-dev pkgconf libompl-dev
  googletest libgtest-dev libbenchmark-dev
  libmujoco-dev libqhull-dev libgl-dev
  gnuplot-nox
  python3 python3-numpy python3-scipy
  python3-dev pybind11-dev python3-pytest python3-matplotlib python3-pandas python3-yaml
  libcairo2-dev libfontconfig-dev fonts-dejavu-core ffmpeg
  parallel
  time  # /usr/bin/time: the CPU and memory bounds in tests/merge_test.sh, reference_limits_cli_test.sh
)
# the tests of the replay pages and videos (not needed for the command alone)
if [ ${#target[@]} -eq 0 ]; then packages+=(chromium python3-pil); fi
# tests/slurm_test.sh runs the Slurm job array on a one-node Slurm (not needed for the command)
if [ ${#target[@]} -eq 0 ]; then packages+=(slurm-wlm munge); fi
# fuzz/run_short.sh (ctest fuzz_short): libFuzzer with clang 14 (not needed for the command)
if [ ${#target[@]} -eq 0 ]; then packages+=(clang-14 libclang-rt-14-dev); fi
# the speed guard (ctest speed_guard) and scripts/make_performance.sh count instructions with
# callgrind
if [ ${#target[@]} -eq 0 ]; then packages+=(valgrind); fi
case " $* " in *NHTRACK_BUILD_BENCHMARKS=ON*) packages+=(valgrind) ;; esac
# the controller on a microcontroller (ctest mcu_*, mcu/build.sh): the Arm cross compiler with
# newlib and its C++ library, and QEMU's mps2 boards for the processor-in-the-loop tests
if [ ${#target[@]} -eq 0 ]; then
  packages+=(gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm)
fi
# .ci/run records the commands the tests run (strace) and checks them (scripts/check_tools.sh)
if [ ${#target[@]} -eq 0 ]; then packages+=(strace); fi
if [ $list_only = 1 ]; then printf '%s\n' "${packages[@]}"; exit 0; fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  # quiet, but the whole log is shown if anything fails
  log=$(mktemp)
  if ! { apt-get update -qq && apt-get install -y -qq --no-install-recommends "${missing[@]}"; } > "$log" 2>&1; then
    cat "$log" >&2
    echo "setup: apt-get failed (log above)" >&2
    exit 1
  fi
  rm -f "$log"
fi

build=${NHTRACK_BUILD_DIR:-build}
# a new build directory uses Ninja (unless CMAKE_GENERATOR says otherwise): the command's own
# files compile while the library's still do (Makefiles make them wait for the library), and it
# spends less per file (docs/build.md); an existing one keeps its generator
generator=()
if [ ! -f "$build/CMakeCache.txt" ] && [ -z "${CMAKE_GENERATOR:-}" ] && command -v ninja > /dev/null; then
  generator=(-G Ninja)
fi
cmake -S . -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$build" -j"$(nproc)" "${target[@]}"
