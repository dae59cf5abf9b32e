#!/usr/bin/env bash
# The speed guard (issue 32): counts the instructions of whole `nhtrack` runs with
# `valgrind --tool=callgrind` and fails when one exceeds 1.2 x its budget in
# bench/instruction_budgets.tsv. Instruction counts do not depend on the machine's load, so
# this is not a timed test; they do depend on the compiler and its flags (the budgets are for
# the Release build of docs/build.md).
#   usage: bash scripts/speed_guard.sh [NHTRACK] [--print]
#     NHTRACK   the command to count (default build/nhtrack)
#     --print   print the counts as budget lines and do not judge them (for a new budget)
#   environment: SPEED_GUARD_BUDGETS (another budget file), SPEED_GUARD_JOBS (cases counted at
#   once, default 2; the counts are the same for any value)
# Prints one line per case (count, budget, count / budget). Exit 0 when every count is within
# 1.2 x its budget, 1 naming each case beyond it, 2 on bad usage or a failed run, 77 (skipped)
# without valgrind unless NHTRACK_REQUIRE_TOOLS=1 (then 2).
# Determinism: every run is single-threaded (the sweep with --threads 1; its hand-over thread
# waits with 100 ms timeouts and prints progress by the clock, which varies its count by a
# few thousand instructions), the planner's CPU-time budget is lifted (park_slot), figures and
# replay pages are off, and the output goes to a fresh directory whose name has a fixed length.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build/nhtrack
print=0
for a in "$@"; do
  case $a in
    --print) print=1 ;;
    -*) echo "usage: bash scripts/speed_guard.sh [NHTRACK] [--print]" >&2; exit 2 ;;
    *) bin=$a ;;
  esac
done
budgets=${SPEED_GUARD_BUDGETS:-$root/bench/instruction_budgets.tsv}
jobs=${SPEED_GUARD_JOBS:-2}
[ -x "$bin" ] || { echo "speed_guard: NHTRACK: $bin: must be an executable" >&2; exit 2; }
bin=$(realpath "$bin")
[ -r "$budgets" ] || { echo "speed_guard: SPEED_GUARD_BUDGETS: $budgets: must be a readable file" >&2; exit 2; }
if ! valgrind=$(command -v valgrind); then
  echo "speed_guard: valgrind: not found on PATH: skipped (apt-get install valgrind)"
  [ "${NHTRACK_REQUIRE_TOOLS:-0}" = 1 ] && { echo "FAIL: NHTRACK_REQUIRE_TOOLS=1"; exit 2; }
  exit 77
fi
tmp=$(mktemp -d /tmp/speed_guard.XXXXXXXX)
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/nopath"

names=() budget=() args=()
while IFS=$'\t' read -r name b a; do
  [[ -z $name || $name == \#* ]] && continue
  [[ $b =~ ^[0-9]+$ ]] || { echo "speed_guard: $budgets: $name: budget $b: must be a whole number" >&2; exit 2; }
  names+=("$name") budget+=("$b") args+=("$a")
done < "$budgets"
[ ${#names[@]} -gt 0 ] || { echo "speed_guard: $budgets: no cases" >&2; exit 2; }

# count I: case I under callgrind; writes $tmp/I.count (the total Ir) or $tmp/I.failed
count() {
  local i=$1 name=${names[$1]} path=$PATH
  local -a cmd
  read -r -a cmd <<< "${args[$1]}"
  [ "${cmd[0]}" = sweep ] && path=$tmp/nopath
  if PATH=$path "$valgrind" --tool=callgrind --callgrind-out-file="$tmp/$i.cg" \
      --log-file="$tmp/$i.vg" "$bin" "${cmd[@]}" --out "$tmp/out$i" > "$tmp/$i.log" 2>&1; then
    sed -n 's/^summary: \([0-9]*\)$/\1/p' "$tmp/$i.cg" > "$tmp/$i.count"
  else
    touch "$tmp/$i.failed"
  fi
}

start=$SECONDS
running=0
for i in "${!names[@]}"; do
  count "$i" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n
    running=$((running - 1))
  fi
done
wait

status=0
for i in "${!names[@]}"; do
  name=${names[$i]}
  if [ -e "$tmp/$i.failed" ] || [ ! -s "$tmp/$i.count" ]; then
    echo "speed_guard: $name: nhtrack ${args[$i]}: the run failed:"
    cat "$tmp/$i.log" "$tmp/$i.vg"
    status=2
    continue
  fi
  n=$(cat "$tmp/$i.count")
  b=${budget[$i]}
  if [ "$print" = 1 ]; then
    printf '%s\t%s\t%s\n' "$name" "$n" "${args[$i]}"
    continue
  fi
  ratio=$(awk -v n="$n" -v b="$b" 'BEGIN { if (b > 0) printf "%.3f", n / b; else print "inf" }')
  if [ "$b" -gt 0 ] && [ $((n * 10)) -le $((b * 12)) ]; then
    printf '%-20s %12d instructions, budget %12d, %s x: ok\n' "$name" "$n" "$b" "$ratio"
  else
    printf '%-20s %12d instructions, budget %12d, %s x: OVER\n' "$name" "$n" "$b" "$ratio"
    echo "speed_guard: $name: $n instructions: must be <= 1.2 x the budget $b" \
      "($budgets; raising a budget is a commit that says why)"
    [ "$status" = 0 ] && status=1
  fi
done
echo "speed_guard: ${#names[@]} cases in $((SECONDS - start)) s (valgrind --tool=callgrind, $jobs at once)"
exit "$status"
