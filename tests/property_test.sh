#!/usr/bin/env bash
# Property: any input ends with exit 0 or 2 within the bounds (10 s of CPU time, 1 GB of address
# space) - or, for `run`, 3 (README: the run diverged or ran out of steps, its partial trace
# written) - and an exit 2 leaves nothing written (the --out directory absent or empty) and says
# why on stderr.
# The inputs are seeded mutations of the built-in scenarios, expressions and samples
# (tests/property_cases.py), run through `nhtrack validate`, `reference` and `run`.
# usage: tests/property_test.sh NHTRACK SOURCE_DIR [CASES [SEED]]
#   CASES (default 100, or NHTRACK_PROPERTY_CASES) cases from SEED (default 1); failing cases
#   are kept in $NHTRACK_PROPERTY_KEEP (default: a directory printed at the end)
#   NHTRACK_SANITIZED=1 (an ASan build): 60 s of CPU per case and no address-space limit (ASan
#   reserves terabytes of it); the bounds themselves are measured on the Release build.
set -u
bin=$(realpath "$1")
src=$(realpath "$2")
cases=${3:-${NHTRACK_PROPERTY_CASES:-100}}
seed=${4:-1}
py=/usr/bin/python3
# 10 s of CPU time (RLIMIT_CPU: on a shared machine the wall clock measures the neighbours;
# a wall-clock backstop of 30x that catches a process that sleeps or waits)
secs=10
limit=(prlimit --as=$((1 << 30)) --cpu=$secs:$((secs + 1)))
if [ "${NHTRACK_SANITIZED:-0}" = 1 ] || [ "${NHTRACK_SANITIZED:-}" = ON ]; then secs=60; limit=(prlimit --cpu=$secs:$((secs + 1))); fi
work=$(mktemp -d)
keep=${NHTRACK_PROPERTY_KEEP:-$(mktemp -d /tmp/nhtrack_property_failures.XXXX)}
trap 'rm -rf "$work"' EXIT
export NHTRACK_SCENARIO_DIR="$src/scenarios"

fails=0
declare -A exits=()
batch=50
for ((first = 0; first < cases; first += batch)); do
  n=$((cases - first < batch ? cases - first : batch))
  rm -rf "${work:?}"/*
  "$py" "$src/tests/property_cases.py" "$src" "$work" "$seed" "$first" "$n" || exit 1
  for ((i = first; i < first + n; ++i)); do
    d=$work/$i
    args=()
    while IFS= read -r a; do args+=("${a//@CASE@/$d}"); done < "$d/args"
    start=$EPOCHREALTIME
    (cd "$d" && exec timeout -s KILL $((30 * secs)) "${limit[@]}" "$bin" "${args[@]}") > "$d/stdout" 2> "$d/stderr"
    rc=$?
    took=$(awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f", b - a }')
    exits[$rc]=$((${exits[$rc]:-0} + 1))
    why=""
    if [ $rc = 152 ]; then why="over ${secs} s of CPU time (SIGXCPU)"
    elif [ $rc = 137 ]; then why="killed after $((30 * secs)) s of wall-clock time"
    elif [ $rc = 3 ] && [ "${args[0]}" = run ] && [ -e "$d/out/trace.csv" ]; then
      :  # README: the run diverged or ran out of steps; its partial trace is kept
    elif [ $rc != 0 ] && [ $rc != 2 ]; then why="exit $rc"
    elif [ $rc = 2 ] && [ -d "$d/out" ] && [ -n "$(ls -A "$d/out")" ]; then
      why="exit 2 but $d/out holds: $(ls -A "$d/out" | tr '\n' ' ')"
    elif [ $rc = 2 ] && [ ! -s "$d/stderr" ]; then why="exit 2 without a message"
    elif [ $rc = 0 ] && [ "${args[0]}" != validate ] && [ ! -d "$d/out" ]; then
      why="exit 0 but no $d/out"
    fi
    if [ -n "$why" ]; then
      fails=$((fails + 1))
      echo "FAIL case $i ($(cat "$d/kind"), seed $seed, ${took} s): $why"
      echo "  nhtrack ${args[*]}"
      tail -5 "$d/stderr" | sed 's/^/  stderr: /'
      rm -rf "$d/out"
      cp -r "$d" "$keep/case_$i"
    fi
  done
done
summary="$cases cases (seed $seed):"
for rc in "${!exits[@]}"; do summary+=" exit $rc: ${exits[$rc]};"; done
echo "$summary $fails failed"
[ $fails = 0 ] && rmdir "$keep" 2> /dev/null
[ $fails = 0 ] || echo "failing cases kept in $keep"
exit $((fails > 0))
