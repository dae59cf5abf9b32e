#!/usr/bin/env bash
# Builds the libFuzzer targets (not part of the default build): clang-14 with
# -fsanitize=fuzzer,address,undefined, from the few library sources each target needs
# (objects are kept in OUT_DIR/obj and rebuilt when their source is newer).
# usage: fuzz/build.sh [OUT_DIR]   (default build-fuzz); needs clang-14, libclang-rt-14-dev
set -eu
src=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$src/build-fuzz}
mkdir -p "$out/obj"
cxx=${CXX_FUZZ:-clang++-14}
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -I"$src/include" -I"$src/src" $(pkg-config --cflags eigen3 ginac muparser yaml-cpp))
libs=($(pkg-config --libs ginac muparser yaml-cpp))
obj() {  # SOURCE (relative to the source tree) -> prints its object
  local o="$out/obj/$(echo "$1" | tr / _).o"
  if [ ! -e "$o" ] || [ "$src/$1" -nt "$o" ]; then
    "$cxx" "${flags[@]}" -c -o "$o" "$src/$1"
  fi
  echo "$o"
}
common=(src/core/error.cpp src/io/yaml_reader.cpp src/model/robot.cpp)
link() {  # TARGET SOURCES...
  local t=$1
  shift
  local objs=()
  for s in "$@" "${common[@]}"; do objs+=("$(obj "$s")"); done
  "$cxx" "${flags[@]}" -o "$out/$t" "${objs[@]}" "${libs[@]}"
  echo "built $out/$t"
}
link fuzz_expression fuzz/fuzz_expression.cpp src/reference/expression.cpp \
  src/reference/expression_compile.cpp
# fuzz_samples_csv.cpp is written but not built: samples_csv.cpp needs trace_csv_header()
# from src/io/output.cpp, which pulls in the simulator and the scenario (most of the library)
