#!/usr/bin/env bash
# Installs the built project into a temporary prefix and builds examples/ against it with
# find_package(nhtrack), then runs the first example.
# usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
test -f "$tmp/prefix/lib/cmake/nhtrack/nhtrackConfig.cmake"
test -f "$tmp/prefix/include/nhtrack/sim/simulator.hpp"
test -f "$tmp/prefix/share/nhtrack/scenarios/parallel.yaml"
cmake -S "$src/examples" -B "$tmp/ex" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release > "$tmp/cfg.log"
cmake --build "$tmp/ex" -j2 > "$tmp/build.log"
"$tmp/ex/01_track_line"
NHTRACK_SCENARIO_DIR="$tmp/prefix/share/nhtrack/scenarios" "$tmp/ex/02_kanayama_circle"
# the installed command reads its own prefix's data, even with the source tree present
"$tmp/prefix/bin/nhtrack" list > "$tmp/list.out"
grep -q "(read from $tmp/prefix/share/nhtrack/scenarios)" "$tmp/list.out" ||
  { echo "installed nhtrack does not read its prefix's scenarios: $(head -1 "$tmp/list.out")"; exit 1; }
# the controller alone (issue 30): find_package(nhtrack REQUIRED COMPONENTS controller) and
# pkg-config nhtrack-controller; the program links nothing but the C and C++ runtimes
test -f "$tmp/prefix/lib/pkgconfig/nhtrack-controller.pc"
cmake -S "$src/tests/controller_consumer" -B "$tmp/cc" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$tmp/cc.log" || { cat "$tmp/cc.log"; exit 1; }
cmake --build "$tmp/cc" > "$tmp/cc_build.log" || { cat "$tmp/cc_build.log"; exit 1; }
"$tmp/cc/consumer"
g++ -O2 -o "$tmp/consumer_pc" "$src/tests/controller_consumer/main.cpp" \
  $(PKG_CONFIG_PATH="$tmp/prefix/lib/pkgconfig" pkg-config --cflags --libs nhtrack-controller)
"$tmp/consumer_pc" > /dev/null
for exe in "$tmp/cc/consumer" "$tmp/consumer_pc"; do
  needed=$(readelf -d "$exe" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | sort | tr '\n' ' ')
  for lib in $needed; do
    case $lib in
      libstdc++.so.*|libm.so.*|libgcc_s.so.*|libc.so.*|ld-linux*) ;;
      *) echo "the controller-only program $exe links $lib (all: $needed)"; exit 1 ;;
    esac
  done
  echo "controller-only program links: $needed"
done
echo "installed package works with find_package(nhtrack) and find_package(nhtrack COMPONENTS controller)"
