#!/usr/bin/env bash
# `nhtrack merge` takes only shards that make the unsharded sweep: each run index exactly once,
# in the shard that claims it, with the seed --seed gives it, the shards of one sweep, and
# well-formed files. Anything else is exit 2 with FILE:LINE:COL: FIELD: VALUE: rule (or
# FIELD: VALUE: rule), and nothing written. Also `sweep`'s bounds on --shard, --runs and --seed,
# and a run that throws recorded as a failed row.
#   usage: merge_test.sh NHTRACK_BINARY
set -euo pipefail
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
fail() { echo "FAIL: $*" >&2; exit 1; }

args=(circle --runs 7 --seed 5 --vary 'robot.mass_kg=rel(50%)' --set duration_s=1 --threads 1)
"$bin" sweep "${args[@]}" --out whole > /dev/null 2>&1
"$bin" sweep "${args[@]}" --shard 1/2 --out s1 > /dev/null 2>&1
"$bin" sweep "${args[@]}" --shard 2/2 --out s2 > /dev/null 2>&1
"$bin" merge s1 s2 --out good > /dev/null
cmp whole/runs.csv good/runs.csv || fail "the good merge differs from the unsharded sweep"

# bad NAME PATTERN DIR...: merge exits 2, says PATTERN (grep -E) and writes nothing
bad() {
  local name=$1 pattern=$2 rc=0
  shift 2
  rm -rf out
  "$bin" merge "$@" --out out > /dev/null 2> err || rc=$?
  [ "$rc" -eq 2 ] || fail "$name: exit $rc, expected 2: $(cat err)"
  grep -qE -- "$pattern" err || fail "$name: message '$(cat err)' does not match '$pattern'"
  ! grep -q "internal error" err || fail "$name: $(cat err)"
  [ ! -e out ] || fail "$name: wrote $(ls out)"
}
# copy DIR NEW: a shard to tamper with
copy() { rm -rf "$2"; cp -r "$1" "$2"; }

# a row repeated inside a shard (sweep.json's count fixed up too, so only the rows tell)
copy s1 dup
sed -n 2p dup/runs.csv >> dup/runs.csv
sed -i 's/"runs": 4,/"runs": 5,/' dup/sweep.json
bad "row repeated" '^dup/runs.csv:6:1: run: 0: appears twice \(also dup/runs.csv:2\)$' dup s2

# a one-shard sweep holding run 0 in place of run 1
copy whole swap
row0=$(sed -n 2p swap/runs.csv)
sed -i "3s/.*/$row0/" swap/runs.csv
bad "run 0 in place of run 1" '^swap/runs.csv:3:1: run: 0: appears twice' swap
# and shard 2/2 holding run 0 in place of run 1
copy s2 wrong
sed -i "2s/.*/$row0/" wrong/runs.csv
bad "run of another shard" '^wrong/runs.csv:2:1: run: 0: is not in shard 2/2' s1 wrong

# a row's seed is not the one --seed gives its run
copy s2 seed
sed -i '2s/^1,[0-9]*,/1,12345,/' seed/runs.csv
bad "seed" '^seed/runs.csv:2:3: seed: 12345: is not run 1.s seed under --seed 5' s1 seed

# a row missing from a shard (sweep.json says 3)
copy s2 short
sed -i '$d' short/runs.csv
bad "row missing" "merge: run 5: is missing \(shard 2/2" s1 short

# the shard claims: given twice, out of range, a different M
copy s2 twice
sed -i 's|"shard": "2/2"|"shard": "1/2"|' twice/sweep.json
bad "shard twice" 'twice/sweep.json: shard: 1/2: is given twice|s1/sweep.json: shard: 1/2: is given twice' s1 twice
copy s2 range
sed -i 's|"shard": "2/2"|"shard": "3/2"|' range/sweep.json
bad "shard out of range" '^range/sweep.json: shard: 3/2: must be "K/M" with 1 <= K <= M <= runs_requested' s1 range
bad "missing shard" '^merge: 2/2: shard is missing$' s1

# not the same sweep: scenario, seed, runs, vary
copy s2 scen
sed -i 's|"scenario": "circle"|"scenario": "line"|' scen/sweep.json
bad "scenario" '^scen/sweep.json: scenario: line: differs from s1/sweep.json' s1 scen
copy s2 vary
sed -i 's|robot.mass_kg=rel(50%)|robot.mass_kg=rel(40%)|' vary/sweep.json
bad "vary" '^vary/sweep.json: vary: .*differs from s1/sweep.json' s1 vary
# the drawn keys: runs.csv's columns must be the ones sweep.json's vary names
copy s1 keys1
copy s2 keys2
sed -i 's|robot.mass_kg=rel|robot.yaw_inertia_kg_m2=rel|' keys1/sweep.json keys2/sweep.json
bad "drawn keys" '^keys1/runs.csv:1:1: runs.csv: run,seed,robot.mass_kg,.*: header must be' keys1 keys2

# malformed files
copy s2 num
sed -i '2s/^1,/x1,/' num/runs.csv
bad "run not a number" '^num/runs.csv:2:1: run: x1: must be a run index in 0..6' s1 num
copy s2 metric
sed -i '2s/^\([^,]*,[^,]*,[^,]*,ok,[^,]*,[^,]*,\)[^,]*/\1abc/' metric/runs.csv
bad "metric not a number" '^metric/runs.csv:2:[0-9]+: final_abs_x_e_m: abc: must be a number' s1 metric
copy s2 trunc
sed -i '2s/,[^,]*,[^,]*$//' trunc/runs.csv
bad "short row" '^trunc/runs.csv:2:1: runs.csv: [0-9]+ fields: a row has' s1 trunc
copy s2 quote
sed -i '2s/,ok,/,o"k,/' quote/runs.csv
bad "stray quote" '^quote/runs.csv:2:[0-9]+: runs.csv: ": a quote may only start a field' s1 quote
copy s2 open
sed -i '2s/$/"oops/' open/runs.csv
bad "open quote" '^open/runs.csv:2:[0-9]+: runs.csv: "oops: a quoted field is not closed$' s1 open
mkdir -p empty1 empty2
: > empty1/sweep.json
: > empty2/sweep.json
cp s1/runs.csv empty1/
cp s2/runs.csv empty2/
bad "empty sweep.json" '^empty1/sweep.json:1:1: sweep.json: \(empty\): is not valid JSON' empty1 empty2
echo '{}' > empty1/sweep.json
bad "sweep.json without keys" '^empty1/sweep.json: scenario: \(missing\): is required' empty1 s2
copy s2 badjson
sed -i '3s/.*/  "seed": ,/' badjson/sweep.json
bad "broken JSON" '^badjson/sweep.json:3:[0-9]+: sweep.json: \(not JSON\): is not valid JSON' s1 badjson
copy s2 hugenum
sed -i '3s/.*/  "seed": 0.8e41130831500088,/' hugenum/sweep.json
bad "number out of double's range (found by fuzz_merge)" '^hugenum/sweep.json: sweep.json: \(not readable\): is not valid JSON: .*number overflow' s1 hugenum
copy s2 nocsv
rm nocsv/runs.csv
bad "no runs.csv" '^merge: nocsv: has no runs.csv' s1 nocsv

# --out one of the shards: refused, the shard left as it was
cp s1/runs.csv keep.csv
rc=0
"$bin" merge s1 s2 --out s1 > /dev/null 2> err || rc=$?
[ "$rc" -eq 2 ] && grep -q '^--out: s1: is the shard directory s1' err || fail "--out a shard: exit $rc: $(cat err)"
cmp keep.csv s1/runs.csv || fail "--out a shard changed it"

# an error leaves an earlier merge's files as they were
copy good again
"$bin" merge s1 dup --out again > /dev/null 2>&1 && fail "merge accepted a repeated row"
cmp good/runs.csv again/runs.csv && cmp good/sweep.json again/sweep.json || fail "a failed merge changed the output"

# sweep: --shard and --runs bounds, before anything runs or is written
sweep_bad() {
  local name=$1 pattern=$2 rc=0
  shift 2
  rm -rf out
  timeout 20 /usr/bin/time -f '%M' -o mem "$bin" sweep circle --seed 1 --vary 'robot.mass_kg=rel(10%)' "$@" --out out > /dev/null 2> err || rc=$?
  [ "$rc" -eq 2 ] || fail "sweep $name: exit $rc, expected 2: $(cat err)"
  grep -qE -- "$pattern" err || fail "sweep $name: message '$(cat err)' does not match '$pattern'"
  [ ! -e out ] || fail "sweep $name: wrote $(ls out)"
  [ "$(tail -n 1 mem)" -lt 300000 ] || fail "sweep $name: peak RSS $(tail -n 1 mem) kB"
}
sweep_bad "--shard 1/2000000000" '^--shard: 1/2000000000: M must be <= --runs \(7\)' --runs 7 --shard 1/2000000000
sweep_bad "--shard 1/3000000000" '^--shard: 1/3000000000: must be K/M with 1 <= K <= M \(e.g. 2/8\)$' --runs 7 --shard 1/3000000000
sweep_bad "--shard +1/2" '^--shard: \+1/2: must be K/M' --runs 7 --shard +1/2
sweep_bad "--shard 1/2x" '^--shard: 1/2x: must be K/M' --runs 7 --shard 1/2x
sweep_bad "--runs 1e9" '^--runs: 1000000000: .*at most 2000000 runs.* M >= 500' --runs 1000000000
# the limit's reason: a streamed shard's peak memory grows by about 250 B a run (2000000 runs:
# < 1 GB; checked < 400 B, as the RSS is noisy); it kept every row (1.4 kB a run) before the
# runs were streamed
rss() {  # rss N: peak RSS [kB] of a sweep of N short runs
  /usr/bin/time -f '%M' -o mem "$bin" sweep line --runs "$1" --seed 1 --vary 'robot.mass_kg=rel(10%)' \
    --set duration_s=0.2 --threads 2 --out "rss$1" > /dev/null 2>&1
  tail -n 1 mem
}
# (not under the sanitizers, whose redzones and quarantine are part of the RSS)
if [ "${NHTRACK_SANITIZED:-0}" != 1 ] && [ "${NHTRACK_SANITIZED:-0}" != ON ]; then
  r1=$(rss 1000)
  r2=$(rss 9000)
  per_run=$(( (r2 - r1) * 1024 / 8000 ))
  echo "sweep rows: $per_run bytes a run of peak RSS"
  [ "$per_run" -lt 400 ] || fail "a sweep run costs $per_run bytes of peak RSS (the limit assumes < 400 B)"
fi
# the check is per shard: 1/499 holds 2004009 runs
rc=0
timeout 20 "$bin" sweep circle --seed 1 --vary 'robot.mass_kg=rel(10%)' --runs 1000000000 --shard 1/499 \
  --out out > /dev/null 2> err || rc=$?
[ "$rc" -eq 2 ] && grep -q "this one holds 2004009" err || fail "--runs 1e9 --shard 1/499: exit $rc: $(cat err)"
# a run that throws something other than bad input (a goal 1e9 m away: std::invalid_argument
# from the speed profile, which aborted the process with 134) is a failed row; the sweep goes on
rc=0
"$bin" sweep park_parallel --runs 2 --vary 'reference.goal[0]=grid(1.5, 1e9)' --threads 2 --out far > /dev/null 2> err || rc=$?
[ "$rc" -eq 2 ] || fail "a run that throws: exit $rc, expected 2: $(tail -c 300 err)"
[ "$(cut -d, -f1,4 far/runs.csv | tail -n +2 | tr '\n' ' ')" = "0,ok 1,invalid_input " ] ||
  fail "a run that throws: rows $(cut -d, -f1,4 far/runs.csv | tr '\n' ' ')"
grep -q "runs 1 (seed [0-9]*); the first: " err || fail "a run that throws is not named: $(cat err)"

# --seed: a whole number in 0..2^64-1, not wrapped, clamped or read as octal
for s in -1 18446744073709551616 99999999999999999999999 010x 0x10 1e3 " 1"; do
  rc=0
  "$bin" sweep circle --runs 2 --seed "$s" --vary 'robot.mass_kg=rel(10%)' --out out > /dev/null 2> err || rc=$?
  [ "$rc" -eq 2 ] && grep -qF -- "--seed: $s: must be a whole number in 0..18446744073709551615" err ||
    fail "--seed '$s': exit $rc: $(cat err)"
  [ ! -e out ] || fail "--seed '$s' wrote out"
done
"$bin" sweep circle --runs 2 --seed 18446744073709551615 --vary 'robot.mass_kg=rel(10%)' --set duration_s=1 \
  --out top > /dev/null 2>&1
grep -q '"seed": 18446744073709551615' top/sweep.json || fail "--seed 2^64-1 not kept"
# a failed row whose message is not UTF-8 (bytes of a user's file echoed in it): the merged
# sweep.json carries U+FFFD for the byte (JSON holds only UTF-8), runs.csv the bytes as written;
# an ok run with a nan metric (issue 29: it merged, then the summary threw a JSON type error
# after runs.csv and sweep.json were written); every metric of both shards nan, then one
copy s1 nan1
copy s2 nan2
/usr/bin/python3 - nan1/runs.csv nan2/runs.csv <<'PY'
import csv, sys
for path in sys.argv[1:]:
    rows = list(csv.reader(open(path)))
    m0 = rows[0].index("final_abs_x_e_m")
    for r in rows[1:]:
        for i in range(m0, len(r) - 1):
            r[i] = "nan"
    csv.writer(open(path, "w"), lineterminator="\n").writerows(rows)
PY
bad "ok run with nan metrics" '^nan1/runs.csv:2:[0-9]+: final_abs_x_e_m: nan: must be finite for a run whose status is ok$' nan1 nan2
copy s1 nan3
awk -F, 'BEGIN { OFS = "," } NR == 3 { $(NF - 1) = "inf" } { print }' s1/runs.csv > nan3/runs.csv
bad "ok run with an infinite metric" '^nan3/runs.csv:3:[0-9]+: saturated_fraction: inf: must be finite for a run whose status is ok$' nan3 s2
# it threw nlohmann's type_error out of merge (exit 1), found by fuzz_merge after 457 722 runs
"$bin" sweep circle --runs 2 --seed 1 --vary 'robot.mass_kg=uniform(-2, -1)' --set duration_s=1 \
  --out fails > /dev/null 2>&1 || true
sed -i "2s/must be finite/must be \xff finite/" fails/runs.csv
rc=0
"$bin" merge fails --out u8 > /dev/null 2> err || rc=$?
[ "$rc" -eq 0 ] || fail "a message that is not UTF-8: exit $rc: $(cat err)"
grep -q "must be "$'\xef\xbf\xbd'" finite" u8/sweep.json || fail "no U+FFFD in sweep.json: $(grep -m1 must u8/sweep.json)"
grep -q "must be "$'\xff'" finite" u8/runs.csv || fail "runs.csv lost the byte"
echo "merge: ok"
