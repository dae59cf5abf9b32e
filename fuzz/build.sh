#!/usr/bin/env bash
# Builds the libFuzzer targets (not part of the default build): clang-14 with
# -fsanitize=fuzzer,address,undefined. The library's sources (CMakeLists.txt's lists
# NHTRACK_SOURCES_*, without MuJoCo) are compiled once into OUT_DIR/libnhtrack_fuzz.a, one
# translation unit per list (OUT_DIR/unity/LIST.cpp includes its sources, as the CMake build's
# unity groups do), each object rebuilt only when the list, one of its sources or a header is
# newer; each target links against it. Four units instead of one per file: Eigen, Boost and
# the rest are parsed four times, not about fifty.
# usage: fuzz/build.sh [OUT_DIR]   (default build-fuzz); needs clang-14, libclang-rt-14-dev
#        FUZZ_JOBS=N (default 2) parallel compilations; ccache is used when it is installed
set -eu
src=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$src/build-fuzz}
mkdir -p "$out/obj"
out=$(cd "$out" && pwd)  # absolute: compile() tells the unity files (OUT_DIR/unity) by their /
cxx=${CXX_FUZZ:-clang++-14}
launcher=()
command -v ccache > /dev/null && launcher=(env CCACHE_BASEDIR="$src" ccache)
# the library is instrumented for ASan and UBSan only; the fuzzer's coverage counters go into
# every object too (-fsanitize=fuzzer-no-link), so mutations that reach new library code count
# FUZZ_SANITIZERS=undefined FUZZ_OPT=-O2 (into another OUT_DIR) builds the targets without ASan,
# several times faster, for the long runs; the default is the full instrumentation
sanitizers=${FUZZ_SANITIZERS:-address,undefined}
opt=${FUZZ_OPT:--O1}
flags=(-std=c++20 -fsized-deallocation "$opt" -gline-tables-only -fsanitize=fuzzer-no-link,"$sanitizers" -fno-sanitize-recover=undefined
       -DFUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
       -I"$src/include" -I"$src/src" -I/usr/include/ompl-1.5
       -DNHTRACK_SOURCE_DIR="\"$src\"" -DNHTRACK_INSTALL_DATADIR="\"\""
       $(pkg-config --cflags eigen3 ginac muparser yaml-cpp))
libs=($(pkg-config --libs ginac muparser yaml-cpp) -lompl -lpthread)

# newest header: an object older than it is rebuilt (coarse, but never stale)
newest_header=$(find "$src/include" "$src/src" -name '*.hpp' -printf '%T@ %p\n' | sort -n | tail -1 | cut -d' ' -f2)
obj_of() { echo "$out/obj/$(echo "$1" | tr / _).o"; }
compile() {  # SOURCE: a path in the source tree, or a unity file (absolute: OUT_DIR/unity/*.cpp)
  local s=$1 o path deps stale=0
  case $s in
    /*) o="$out/obj/unity_$(basename "$s" .cpp).o" path=$s
        deps=("$s" $(grep -o '"[^"]*"' "$s" | tr -d '"')) ;;
    *) o=$(obj_of "$s") path=$src/$s deps=("$src/$s") ;;
  esac
  [ -e "$o" ] || stale=1
  [ "$newest_header" -nt "$o" ] && stale=1
  for d in "${deps[@]}"; do [ "$d" -nt "$o" ] && stale=1; done
  if [ $stale = 1 ]; then
    # no launcher (no ccache): the compiler itself, never an empty command
    ${launcher[@]+"${launcher[@]}"} "$cxx" "${flags[@]}" -c -o "$o.tmp" "$path" && mv "$o.tmp" "$o"
  fi
}
export -f compile obj_of
export src out cxx newest_header
export FLAGS_Q LAUNCHER_Q
FLAGS_Q=$(printf '%q ' "${flags[@]}")
# an empty launcher must stay an empty list: printf '%q ' of no arguments prints '' (a command)
LAUNCHER_Q=
[ ${#launcher[@]} -eq 0 ] || LAUNCHER_Q=$(printf '%q ' "${launcher[@]}")

# one unity file per source list, rewritten only when the list changes
mkdir -p "$out/unity"
units=()
for g in $(sed -n 's/^set(NHTRACK_SOURCES_\([A-Z_]*\)$/\1/p' "$src/CMakeLists.txt"); do
  text=$(sed -n "/^set(NHTRACK_SOURCES_$g\$/,/^)/p" "$src/CMakeLists.txt" | grep -o 'src/[^ )]*\.cpp' |
    sed "s|.*|#include \"$src/&\"|")
  u=$out/unity/$g.cpp
  [ -e "$u" ] && [ "$(cat "$u")" = "$text" ] || printf '%s\n' "$text" > "$u"
  units+=("$u")
done
targets=(expression samples_csv scenario merge)
all=("${units[@]}")
for t in "${targets[@]}"; do all+=("fuzz/fuzz_$t.cpp"); done
printf '%s\n' "${all[@]}" |
  xargs -P "${FUZZ_JOBS:-2}" -I{} bash -c 'eval "flags=($FLAGS_Q)"; eval "launcher=($LAUNCHER_Q)"; compile {}'

lib_objs=()
for u in "${units[@]}"; do lib_objs+=("$out/obj/unity_$(basename "$u" .cpp).o"); done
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
