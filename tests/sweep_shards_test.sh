#!/usr/bin/env bash
# A sweep run as shards, through scripts/sweep_shards.sh (GNU parallel) and through the Slurm
# array script run task by task, merges to the unsharded result: runs.csv byte for byte, and
# sweep.json equal once the timing fields that `nhtrack merge` documents as differing
# (wall_time_s, throughput_runs_per_s, threads) are removed.
#   usage: sweep_shards_test.sh NHTRACK_BINARY SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
args=(circle --runs 23 --seed 5 --vary 'robot.mass_kg=rel(50%)' --vary 'robot.yaw_inertia_kg_m2=uniform(2.5,7.5)'
      --set duration_s=2)

fail() { echo "FAIL: $*" >&2; exit 1; }

same_json() {  # same_json A B: equal apart from the timing fields
  /usr/bin/python3 - "$1" "$2" <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for j in (a, b):
    for k in ("wall_time_s", "throughput_runs_per_s", "threads"):
        j.pop(k)
sys.exit(0 if a == b else 1)
EOF
}

"$bin" sweep "${args[@]}" --threads 2 --out "$tmp/whole" > /dev/null

# GNU parallel, 4 shards
bash "$src/scripts/sweep_shards.sh" -m 4 -j 2 --nhtrack "$bin" --out "$tmp/par" -- "${args[@]}" > /dev/null
cmp "$tmp/whole/runs.csv" "$tmp/par/runs.csv" || fail "sweep_shards.sh: runs.csv differs"
same_json "$tmp/whole/sweep.json" "$tmp/par/sweep.json" || fail "sweep_shards.sh: sweep.json differs"
# each shard really ran a part: 23 runs over 4 shards are 6, 6, 6 and 5 rows (plus the header)
for k in 1 2 3 4; do
  n=$(($(wc -l < "$tmp/par/shards/$k/runs.csv") - 1))
  want=$([ "$k" -le 3 ] && echo 6 || echo 5)
  [ "$n" -eq "$want" ] || fail "shard $k has $n runs, expected $want"
done

# the Slurm array script, one task at a time (the #SBATCH lines are comments to bash)
sweep_args="circle --runs 23 --seed 5 --vary robot.mass_kg=rel(50%) --vary robot.yaw_inertia_kg_m2=uniform(2.5,7.5) --set duration_s=2"
# array task i runs shard i + 1; M from the full array 0-(M-1), or from SHARDS
for id in 0 1; do
  NHTRACK="$bin" OUT="$tmp/slurm" SWEEP_ARGS="$sweep_args" SLURM_ARRAY_TASK_ID=$id \
    SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_MAX=2 SLURM_ARRAY_TASK_COUNT=3 bash "$src/scripts/sweep_slurm.sbatch" > /dev/null
done
# a re-run of task 2 alone: the array 2-2 does not say M, so SHARDS must
rc=0
NHTRACK="$bin" OUT="$tmp/slurm" SWEEP_ARGS="$sweep_args" SLURM_ARRAY_TASK_ID=2 \
  SLURM_ARRAY_TASK_MIN=2 SLURM_ARRAY_TASK_MAX=2 SLURM_ARRAY_TASK_COUNT=1 \
  bash "$src/scripts/sweep_slurm.sbatch" > /dev/null 2> "$tmp/err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "give SHARDS=M" "$tmp/err" || fail "a partial array without SHARDS: exit $rc, $(cat "$tmp/err")"
[ ! -e "$tmp/slurm/shards/3" ] || fail "a rejected task wrote a shard"
NHTRACK="$bin" OUT="$tmp/slurm" SWEEP_ARGS="$sweep_args" SLURM_ARRAY_TASK_ID=2 \
  SLURM_ARRAY_TASK_MIN=2 SLURM_ARRAY_TASK_MAX=2 SLURM_ARRAY_TASK_COUNT=1 SHARDS=3 \
  bash "$src/scripts/sweep_slurm.sbatch" > /dev/null
"$bin" merge "$tmp/slurm/shards/"* --out "$tmp/slurm" > /dev/null
cmp "$tmp/whole/runs.csv" "$tmp/slurm/runs.csv" || fail "sweep_slurm.sbatch: runs.csv differs"
same_json "$tmp/whole/sweep.json" "$tmp/slurm/sweep.json" || fail "sweep_slurm.sbatch: sweep.json differs"

# a missing shard is an error, not a smaller result
rm -r "$tmp/slurm/shards/2"
if "$bin" merge "$tmp/slurm/shards/"* --out "$tmp/bad" > /dev/null 2>&1; then fail "merge accepted a missing shard"; fi
echo "sweep shards: ok"
