#!/usr/bin/env bash
# The build's optimisation options (cmake/NhtrackBuildSpeed.cmake): a bad level is a configure
# error that names the option and the value, and each translation unit gets its level: the
# per-step sources NHTRACK_RELEASE_OPTIMIZATION, the set-up sources and the command
# NHTRACK_COLD_OPTIMIZATION, in the unity build and file by file.
#   usage: bash tests/build_options_test.sh SOURCE_DIR
set -uo pipefail
src=$1
source "$(dirname "$0")/expect.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
configure() {  # DIR ARGS...: a Release configure without the tests, examples and Python
  local dir=$1
  shift
  cmake -S "$src" -B "$tmp/$dir" -DCMAKE_BUILD_TYPE=Release -DNHTRACK_BUILD_TESTS=OFF \
    -DNHTRACK_BUILD_EXAMPLES=OFF -DNHTRACK_BUILD_PYTHON=OFF -DCMAKE_EXPORT_COMPILE_COMMANDS=ON "$@"
}

for opt in NHTRACK_RELEASE_OPTIMIZATION NHTRACK_COLD_OPTIMIZATION; do
  for bad in -O9 O2 "-O2 -march=native"; do
    err=$(configure "bad" "-D$opt=$bad" 2>&1 > /dev/null)
    rc=$?
    err=$(tr -s ' \n' '  ' <<< "$err")  # CMake wraps its message
    [ $rc -ne 0 ] || fail "$opt=$bad: configure exited 0"
    grep -qF "$opt: $bad: must be one of -O0, -O1, -O2, -O3, -Os" <<< "$err" ||
      fail "$opt=$bad: no message naming the option and the value in: $err"
    rm -rf "$tmp/bad"
  done
done

# levels DIR FILE: the -O flags of FILE's compile command, in order (the last one counts)
levels() {
  /usr/bin/python3 - "$tmp/$1/compile_commands.json" "$2" << 'PY'
import json, re, sys
for c in json.load(open(sys.argv[1])):
    if c["file"].endswith(sys.argv[2]):
        print(" ".join(re.findall(r"(?<=\s)-O[0-3s](?=\s)", c["command"])))
        break
else:
    print("(not compiled)")
PY
}
check() {  # DIR FILE WANT
  local got
  got=$(levels "$1" "$2")
  [ "$got" = "$3" ] || fail "$1: $2: compiled with '$got', want '$3'"
}

configure unity > /dev/null 2>&1 || fail "the default configure failed"
check unity unity/nhtrack_sim.cpp "-O2"
check unity unity/nhtrack_setup.cpp "-O2 -O1"
check unity unity/nhtrack_cli_cli.cpp "-O2 -O1"
check unity src/control/adaptive_torque.cpp "(not compiled)"

configure unity_O3 -DNHTRACK_RELEASE_OPTIMIZATION=-O3 -DNHTRACK_COLD_OPTIMIZATION=-O2 > /dev/null 2>&1 ||
  fail "the -O3 / -O2 configure failed"
check unity_O3 unity/nhtrack_sim.cpp "-O3"
check unity_O3 unity/nhtrack_setup.cpp "-O3 -O2"

configure files -DNHTRACK_UNITY_BUILD=OFF > /dev/null 2>&1 || fail "the file-by-file configure failed"
check files src/control/adaptive_torque.cpp "-O2"
check files src/control/adaptive_torque_params.cpp "-O2 -O1"
check files src/io/scenario_yaml.cpp "-O2 -O1"
check files cli/main.cpp "-O2 -O1"
check files unity/nhtrack_sim.cpp "(not compiled)"

[ $fails -eq 0 ] && echo "build options: all checks passed"
exit $((fails > 0))
