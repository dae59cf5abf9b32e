"""Prints the "Sweeps on Slurm" part of docs/performance.md from OUT/slurm.jsonl (written by
scripts/slurm_throughput.sh): the throughput over 1, 2 and 8 shards with Slurm's scheduling
included, the overhead per scheduling wave it implies, the shard size that keeps that overhead
under 5 %, and what to change in scripts/sweep_slurm.sbatch for a real cluster.
    usage: /usr/bin/python3 scripts/slurm_section.py OUT
"""
import json
import math
import sys

out = sys.argv[1]
rows = [json.loads(l) for l in open(f"{out}/slurm.jsonl") if l.strip()]
one = json.load(open(f"{out}/sweep-1/sweep.json"))
runs_per_core_s = one["throughput_runs_per_s"]  # one thread, one process, no scheduling


def waves(r):
    # the array's tasks run `cores` at a time, then the merge job is one more wave
    return math.ceil(r["shards"] / r["cores"]) + 1


def overhead(r):
    # wall time beyond the shards' own work spread over the cores in use, per wave [s]
    busy = min(r["shards"], r["cores"])
    return (r["wall_time_s"] - r["work_s"] / busy) / waves(r)


def share(r):
    # the part of the wall time that is not the shards' work
    return overhead(r) * waves(r) / r["wall_time_s"]


per_wave = max(overhead(r) for r in rows)
# a task's work w [s] keeps the overhead o under 5 % when o / (w + o) <= 0.05, i.e. w >= 19 o
min_work_s = 19 * per_wave
min_runs = min_work_s * runs_per_core_s
print(f"""### Sweeps on Slurm

The sweep above as a Slurm job array of M shards and the merge job, on a one-node Slurm on this
machine (`scripts/slurm_throughput.sh`: munged, slurmctld and slurmd started for the measurement
by `scripts/slurm_local.sh`; the backfill scheduler with its defaults but sched_min_interval=0,
default 2 µs; one CPU per task, so {rows[0]['cores']} tasks at once). The time runs from the
array's `sbatch` to the end of the merge job, so it includes Slurm's scheduling, the process
starts and the merge; "work" is the shards' own sweep time, summed.

| shards M | wall time [s] | work [s] | throughput [runs/s] | overhead per wave [s] | overhead share | load (1 min) |
|---|---|---|---|---|---|---|""")
for r in rows:
    print(f"| {r['shards']} | {r['wall_time_s']:.3g} | {r['work_s']:.3g} | "
          f"{r['runs'] / r['wall_time_s']:.4g} | {overhead(r):.2g} | {share(r):.0%} | "
          f"{r.get('load_1min', float('nan')):.2g} |")
print(f"""
Every merged `runs.csv` was compared with the unsharded one byte for byte. A wave is one round
of tasks on the cores (ceil(M / cores) of them) and the merge job is one more; the overhead per
wave is (wall time − work / tasks at once) / waves, and the overhead share is that overhead
times the waves over the wall time. Here the overhead is at most {per_wave:.2g} s a wave (Slurm's
scheduling passes, the job launch and the process start), so with tasks of only a few seconds
of work it is {min(share(r) for r in rows):.0%} to {max(share(r) for r in rows):.0%} of the
time, and on one machine the threads of one process ({one['throughput_runs_per_s']:.4g} runs/s
on one thread in this run) are faster; Slurm pays when the sweep outgrows a machine. The
machine was shared with other work during this run (load column; 2 cores), which slows the
work as well as the scheduling.

**How big a shard should be.** A task of work w pays about one wave's overhead o, so the
overhead stays under 5 % when o / (w + o) ≤ 0.05, that is w ≥ 19 o ≈ {min_work_s:.2g} s of work
per task, or about {float(f"{min_runs:.2g}"):,.0f} runs of `parallel` per CPU of a task at
{runs_per_core_s:.4g} runs/s per core (scale by your scenario's runs/s: `nhtrack sweep` prints
it, and by `--cpus-per-task`). A real cluster's scheduler passes, node start-up and shared file
system add to o, so measure o there the same way (submit the array for a few M and time it to
the end of the merge, as `scripts/slurm_throughput.sh` does here) and prefer shards of minutes:
M = N / (runs per shard), for example 10⁶ runs of `parallel` in shards of 10⁵ is M = 10.

### Running the array on a cluster

`scripts/sweep_slurm.sbatch` runs array task i as shard i + 1 of M; M is the array's size when
the array is `0-(M-1)`, or `SHARDS=M` (needed to re-run some tasks). `tests/slurm_test.sh` runs
it on a one-node Slurm started by the test: 8 shards and the dependent merge give the unsharded
`runs.csv` byte for byte; a failed task leaves the merge cancelled with nothing merged (a merge
by hand exits 2 naming the missing shard); re-running that task alone merges to the same result;
`scancel` of the array merges nothing.

```sh
export OUT=/shared/$USER/big NHTRACK=/shared/bin/nhtrack    # visible from every node
export SWEEP_ARGS="parallel --runs 1000000 --seed 42 --vary robot.mass_kg=rel(50%)"
jid=$(sbatch --parsable --array=0-9 scripts/sweep_slurm.sbatch)
sbatch --dependency=afterok:$jid --kill-on-invalid-dep=yes --output="$OUT/merge.log" \\
  --wrap "$NHTRACK merge $OUT/shards/* --out $OUT"
# a failed task 3: re-run it alone, then submit the merge again
jid=$(sbatch --parsable --array=3 --export=ALL,SHARDS=10 scripts/sweep_slurm.sbatch)
```

What to change in the script's `#SBATCH` lines (or override on the `sbatch` command line,
which wins) for a real cluster:

- **Partition and account**: add `#SBATCH --partition=NAME` (and `--account=NAME` where the
  site wants one); without it the site's default partition is used.
- **Time limit**: `#SBATCH --time=01:00:00` is per task. Set it from the shard's work
  (runs per shard ÷ runs/s per task) with a margin; a task that hits it is killed, writes no
  shard (outputs are renamed into place only when complete) and so blocks the merge: re-run it.
- **Array size and throttle**: `--array=0-(M-1)`; `--array=0-999%50` runs at most 50 tasks at
  once (be kind to a shared queue; the `%N` does not change M).
- **CPUs**: `--cpus-per-task=T` gives each task T threads (`--threads $SLURM_CPUS_PER_TASK`);
  a task's runs/s grows with T as the threads table above shows.
- **Output paths**: `OUT` (the shards and the merged result) and the log
  (`#SBATCH --output=nhtrack-sweep-%A_%a.log`, relative to the submit directory) must be on a
  file system that the compute nodes and the merge job share; Slurm does not create the log's
  directory. `NHTRACK` must name the same binary on every node.
- **Bad-input runs**: a shard with runs rejected as bad input still writes its shard but exits
  2, which fails the task and so the `afterok` merge; read the task's log, then merge by hand.""")
