#!/usr/bin/env bash
# Builds the libFuzzer targets (not part of the default build): clang-14 with
# -fsanitize=fuzzer,address,undefined. The library's sources (CMakeLists.txt's lists
# NHTRACK_SOURCES_SIM and NHTRACK_SOURCES_SETUP, without MuJoCo) are compiled once, file by file,
# into OUT_DIR/libnhtrack_fuzz.a,
# each object rebuilt only when its source or a header is newer; each target links against it.
# usage: fuzz/build.sh [OUT_DIR]   (default build-fuzz); needs clang-14, libclang-rt-14-dev
#        FUZZ_JOBS=N (default 2) parallel compilations; ccache is used when it is installed
set -eu
src=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$src/build-fuzz}
mkdir -p "$out/obj"
cxx=${CXX_FUZZ:-clang++-14}
launcher=()
command -v ccache > /dev/null && launcher=(env CCACHE_BASEDIR="$src" ccache)
# the library is instrumented for ASan and UBSan only; the fuzzer's coverage counters go into
# every object too (-fsanitize=fuzzer-no-link), so mutations that reach new library code count
# FUZZ_SANITIZERS=undefined FUZZ_OPT=-O2 (into another OUT_DIR) builds the targets without ASan,
# several times faster, for the long runs; the default is the full instrumentation
sanitizers=${FUZZ_SANITIZERS:-address,undefined}
opt=${FUZZ_OPT:--O1}
flags=(-std=c++20 -fsized-deallocation "$opt" -g -fsanitize=fuzzer-no-link,"$sanitizers" -fno-sanitize-recover=undefined
       -DFUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
       -I"$src/include" -I"$src/src" -I/usr/include/ompl-1.5
       -DNHTRACK_SOURCE_DIR="\"$src\"" -DNHTRACK_INSTALL_DATADIR="\"\""
       $(pkg-config --cflags eigen3 ginac muparser yaml-cpp))
libs=($(pkg-config --libs ginac muparser yaml-cpp) -lompl -lpthread)

# newest header: an object older than it is rebuilt (coarse, but never stale)
newest_header=$(find "$src/include" "$src/src" -name '*.hpp' -printf '%T@ %p\n' | sort -n | tail -1 | cut -d' ' -f2)
obj_of() { echo "$out/obj/$(echo "$1" | tr / _).o"; }
compile() {  # SOURCE (relative to the source tree)
  local o
  o=$(obj_of "$1")
  if [ ! -e "$o" ] || [ "$src/$1" -nt "$o" ] || [ "$newest_header" -nt "$o" ]; then
    # no launcher (no ccache): the compiler itself, never an empty command
    ${launcher[@]+"${launcher[@]}"} "$cxx" "${flags[@]}" -c -o "$o.tmp" "$src/$1" && mv "$o.tmp" "$o"
  fi
}
export -f compile obj_of
export src out cxx newest_header
export FLAGS_Q LAUNCHER_Q
FLAGS_Q=$(printf '%q ' "${flags[@]}")
# an empty launcher must stay an empty list: printf '%q ' of no arguments prints '' (a command)
LAUNCHER_Q=
[ ${#launcher[@]} -eq 0 ] || LAUNCHER_Q=$(printf '%q ' "${launcher[@]}")

lib_sources=($(sed -n '/^set(NHTRACK_SOURCES_/,/^)/p' "$src/CMakeLists.txt" | grep -o 'src/[^ )]*\.cpp'))
targets=(expression samples_csv scenario merge)
all=("${lib_sources[@]}")
for t in "${targets[@]}"; do all+=("fuzz/fuzz_$t.cpp"); done
printf '%s\n' "${all[@]}" |
  xargs -P "${FUZZ_JOBS:-2}" -I{} bash -c 'eval "flags=($FLAGS_Q)"; eval "launcher=($LAUNCHER_Q)"; compile {}'

lib_objs=()
for s in "${lib_sources[@]}"; do lib_objs+=("$(obj_of "$s")"); done
lib=$out/libnhtrack_fuzz.a
stale=0
[ -e "$lib" ] || stale=1
for o in "${lib_objs[@]}"; do [ "$o" -nt "$lib" ] && stale=1; done
[ $stale = 1 ] && { rm -f "$lib"; ar rcs "$lib" "${lib_objs[@]}"; }

for t in "${targets[@]}"; do
  "$cxx" -std=c++20 -g -fsanitize=fuzzer,"$sanitizers" -o "$out/fuzz_$t.tmp" \
    "$(obj_of "fuzz/fuzz_$t.cpp")" "$lib" "${libs[@]}"
  mv "$out/fuzz_$t.tmp" "$out/fuzz_$t"  # a running fuzzer keeps its binary
  echo "built $out/fuzz_$t"
done
