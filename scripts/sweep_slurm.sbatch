#!/bin/bash
# One nhtrack sweep as a Slurm job array: array task i (0 <= i < M) runs shard i + 1 of M and
# writes $OUT/shards/<i+1>. The merge is a second job that runs once every task has succeeded.
# The merged runs.csv equals the unsharded sweep's byte for byte (sweep.json too, apart from
# wall_time_s, throughput_runs_per_s and threads). tests/slurm_test.sh runs all of this on a
# one-node Slurm; docs/performance.md ("Sweeps on Slurm") says what to change for a cluster.
#
# Submit (M = 16 shards: the array range is inclusive, so it is 0-(M-1)); OUT must be on a file
# system that every node and the merge job see:
#   export OUT=/shared/$USER/big NHTRACK=/shared/bin/nhtrack
#   jid=$(sbatch --parsable --array=0-15 scripts/sweep_slurm.sbatch)
#   sbatch --dependency=afterok:$jid --kill-on-invalid-dep=yes --job-name=nhtrack-merge \
#     --output="$OUT/merge.log" --wrap "$NHTRACK merge $OUT/shards/* --out $OUT"
# If a task fails, afterok is never met and --kill-on-invalid-dep cancels the merge (nothing is
# merged). Re-run the failed shard with the array's size given, then submit the merge again:
#   jid=$(sbatch --parsable --array=3 --export=ALL,SHARDS=16 scripts/sweep_slurm.sbatch)
# Throttle: --array=0-1023%64 runs at most 64 tasks at once.
# Edit SWEEP_ARGS below, or pass them in the environment (sbatch exports it by default):
#   SWEEP_ARGS="parallel --runs 100000 --seed 42 --vary robot.mass_kg=rel(50%)" sbatch ...
# Each task uses --threads $SLURM_CPUS_PER_TASK. A task's exit status is nhtrack sweep's (0; 2 if
# some runs were bad input, which still writes the shard, but fails the task and so blocks an
# afterok merge: run the merge by hand after reading the task's log; 3/4/5 with --strict).
# Without Slurm, the same script runs one shard per call (tests/sweep_shards_test.sh does):
#   SLURM_ARRAY_TASK_ID=2 SHARDS=4 bash scripts/sweep_slurm.sbatch
#
#SBATCH --job-name=nhtrack-sweep
#SBATCH --array=0-15
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=nhtrack-sweep-%A_%a.log
set -euo pipefail

NHTRACK=${NHTRACK:-nhtrack}
OUT=${OUT:-out/sweep-slurm}
SWEEP_ARGS=${SWEEP_ARGS:-"parallel --runs 100000 --seed 42 --vary robot.mass_kg=rel(50%) --vary robot.yaw_inertia_kg_m2=rel(50%)"}

fail() { echo "sweep_slurm: $*" >&2; exit 2; }
id=${SLURM_ARRAY_TASK_ID:-}
[ -n "$id" ] || fail "not an array task: submit with sbatch --array=0-(M-1) (see the header)"
# M: SHARDS, else the size of the array, which must then be 0-(M-1) (a re-run of some tasks
# or an array with a step does not say M)
if [ -n "${SHARDS:-}" ]; then
  m=$SHARDS
else
  m=${SLURM_ARRAY_TASK_COUNT:-}
  [ -n "$m" ] && [ "${SLURM_ARRAY_TASK_MIN:-0}" = 0 ] && [ "${SLURM_ARRAY_TASK_MAX:-$((m - 1))}" = $((m - 1)) ] ||
    fail "array ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?} of ${m:-?} tasks is not 0-(M-1): give SHARDS=M (e.g. --export=ALL,SHARDS=16)"
fi
[[ "$m" =~ ^[1-9][0-9]*$ ]] || fail "SHARDS: $m: must be an integer >= 1"
[[ "$id" =~ ^[0-9]+$ ]] && [ "$id" -lt "$m" ] || fail "SLURM_ARRAY_TASK_ID: $id: must be in 0..$((m - 1)) for $m shards"
k=$((id + 1))
mkdir -p "$OUT/shards"
# SWEEP_ARGS is split on spaces (no quoting inside it)
read -r -a args <<< "$SWEEP_ARGS"
exec "$NHTRACK" sweep "${args[@]}" --threads "${SLURM_CPUS_PER_TASK:-1}" --shard "$k/$m" \
  --out "$OUT/shards/$k"
