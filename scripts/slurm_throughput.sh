#!/usr/bin/env bash
# Sweep throughput through Slurm on this machine, scheduling included: a one-node Slurm
# (scripts/slurm_local.sh) runs the sweep of scripts/make_performance.sh as an array of M = 1, 2
# and 8 shards (scripts/sweep_slurm.sbatch, one CPU per task, so as many tasks at once as the
# node has cores) and the afterok merge job. Each line of OUT/slurm.jsonl is one M:
#   wall_time_s  from the array's sbatch to the end of the merge job (polled every 0.1 s)
#   work_s       the shards' own sweep time, summed (wall_time_s of each shard's sweep.json)
#   cores        the node's CPUs; waves = ceil(M / cores) + 1 (the merge is a job too)
#   load_1min    the 1-minute load average when the merge ended (other work on the machine)
# scripts/make_performance.py turns them into the "Sweeps on Slurm" table. Every merged runs.csv
# is compared with the unsharded one (OUT/sweep-1/runs.csv; made here if absent).
#   usage: bash scripts/slurm_throughput.sh NHTRACK OUT
set -euo pipefail
bin=$(realpath "$1")
out=$(realpath -m "$2")
src=$(cd "$(dirname "$0")/.." && pwd)
sweep_args="parallel --runs 2000 --seed 1 --vary robot.mass_kg=rel(50%) --vary robot.yaw_inertia_kg_m2=rel(50%)"
read -r -a args <<< "$sweep_args"
mkdir -p "$out"
[ -f "$out/sweep-1/runs.csv" ] || "$bin" sweep "${args[@]}" --threads 1 --out "$out/sweep-1" > /dev/null 2>&1

source "$src/scripts/slurm_local.sh"
work=$(mktemp -d)
trap 'slurm_down; rm -rf "$work"' EXIT
trap 'exit 1' INT TERM
slurm_up "$work/slurm"
cores=$(nproc)
rm -f "$out/slurm.jsonl"
for m in 1 2 8; do
  d="$out/slurm-$m"
  rm -rf "$d"
  mkdir -p "$d"
  start=$(date +%s.%N)
  jid=$(OUT="$d" NHTRACK="$bin" SWEEP_ARGS="$sweep_args" sbatch --parsable --array=0-$((m - 1)) \
        --cpus-per-task=1 --output="$d/task-%a.log" "$src/scripts/sweep_slurm.sbatch")
  mid=$(sbatch --parsable --dependency="afterok:$jid" --kill-on-invalid-dep=yes --output="$d/merge.log" \
        --wrap "$bin merge $d/shards/* --out $d")
  slurm_wait "$mid"
  end=$(date +%s.%N)
  [ "$(slurm_states "$mid")" = COMPLETED ] || { echo "slurm_throughput: merge for M = $m: $(slurm_states "$mid")" >&2; exit 1; }
  cmp "$out/sweep-1/runs.csv" "$d/runs.csv"  # the merged result is the unsharded one
  w=$(/usr/bin/python3 -c 'import json, sys; print(sum(json.load(open(f"{sys.argv[1]}/shards/{k}/sweep.json"))["wall_time_s"] for k in range(1, int(sys.argv[2]) + 1)))' "$d" "$m")
  load=$(cut -d' ' -f1 /proc/loadavg)
  echo "{\"shards\": $m, \"runs\": 2000, \"cores\": $cores, \"wall_time_s\": $(awk "BEGIN { print $end - $start }"), \"work_s\": $w, \"load_1min\": $load}" >> "$out/slurm.jsonl"
done
cat "$out/slurm.jsonl"
