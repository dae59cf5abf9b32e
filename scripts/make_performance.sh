#!/usr/bin/env bash
# Regenerates docs/performance.md and docs/figures/work_precision.svg: Google Benchmark medians
# and worst cases, callgrind instruction counts of the right-hand side, the side-by-side
# comparison with SciPy, the work-precision tables and figure, the cost of a fresh process,
# sweep throughput on 1 and 2 threads, in shards (GNU parallel) and as a Slurm job array on a
# one-node Slurm (scripts/slurm_throughput.sh), the long sampled-data runs and MuJoCo beside bare
# mj_step (scripts/make_sensing_speed.sh), and the cost of a Python step-API call.
# Everything runs in this one invocation; the load average before and after is on the page.
#   usage: bash scripts/make_performance.sh
#   (NHTRACK_BASE_BENCH, NHTRACK_BASE_LABEL: see the callgrind step)
set -euo pipefail
cd "$(dirname "$0")/.."
# at -O3 throughout, as the page says: its numbers were measured there before the defaults
# became -O2 and, for the set-up code, -O1 (bench/compare_optimization has them side by side)
NHTRACK_BUILD_DIR=build-bench bash scripts/setup.sh -DNHTRACK_BUILD_BENCHMARKS=ON \
  -DNHTRACK_RELEASE_OPTIMIZATION=-O3 -DNHTRACK_COLD_OPTIMIZATION=-O3 > /dev/null
b=build-bench
out=out/performance
rm -rf "$out"
mkdir -p "$out" docs/figures
cut -d' ' -f1-3 /proc/loadavg > "$out/load_before"

$b/bench/nhtrack_bench --benchmark_format=json --benchmark_out="$out/bench.json" \
  --benchmark_out_format=json > /dev/null
# NHTRACK_BASE_BENCH=PATH (a bench binary built from an earlier commit, named by
# NHTRACK_BASE_LABEL) adds its count, measured the same way, for comparison
bash scripts/callgrind_rhs.sh $b/bench/nhtrack_bench ${NHTRACK_BASE_BENCH:-} > "$out/callgrind.json"
echo "${NHTRACK_BASE_LABEL:-}" > "$out/base_label"
NHTRACK_SOLVE_TIME=$b/bench/nhtrack_solve_time bench/compare 5 > "$out/compare.md"
$b/bench/nhtrack_work_precision "$out/work_precision.csv" > "$out/work_precision.md"

# a fresh process: what `nhtrack run` reports, and where the time goes
for i in 1 2 3 4 5; do
  $b/nhtrack run parallel --no-figure --out "$out/run-$i" > /dev/null
  $b/bench/nhtrack_cold_start scenarios/parallel.yaml >> "$out/cold_start.jsonl"
done

# sweeps: threads in one process, and shards as separate processes merged afterwards
sweep=(parallel --runs 2000 --seed 1 --vary 'robot.mass_kg=rel(50%)' --vary 'robot.yaw_inertia_kg_m2=rel(50%)')
for t in 1 2; do
  $b/nhtrack sweep "${sweep[@]}" --threads $t --out "$out/sweep-$t" > /dev/null 2>&1
done
for spec in "2 2" "4 2" "8 2"; do
  read -r m j <<< "$spec"
  start=$(date +%s.%N)
  bash scripts/sweep_shards.sh -m "$m" -j "$j" --nhtrack $b/nhtrack --out "$out/shards-$m" -- "${sweep[@]}" > /dev/null
  end=$(date +%s.%N)
  echo "{\"shards\": $m, \"jobs\": $j, \"wall_time_s\": $(awk "BEGIN { print $end - $start }")}" >> "$out/shards.jsonl"
  cmp "$out/sweep-1/runs.csv" "$out/shards-$m/runs.csv"  # the merged result is the unsharded one
done
# the same sweep as a Slurm job array of 1, 2 and 8 shards on a one-node Slurm
bash scripts/slurm_throughput.sh $b/nhtrack "$out" > /dev/null
# the long sampled runs, and the MuJoCo loop beside bare mj_step ("Sensing speed")
NHTRACK_BENCH_JSON="$out/sensing_speed.json" bash scripts/make_sensing_speed.sh $b > "$out/sensing_speed.md"
cut -d' ' -f1-3 /proc/loadavg > "$out/load_after"

gnuplot <<EOF
set terminal svg size 900,640 font "sans,11"
set output "docs/figures/work_precision.svg"
set datafile separator ","
set logscale xy
set format x "10^{%L}"
set grid
set key bottom left
set multiplot layout 2,2 title "Work against precision (bench/work\\\\_precision.cpp)"
do for [s in "parallel garage"] {
  set xlabel "final-state error vs dop853 at 1e-13"
  set ylabel "right-hand-side evaluations"
  set title s
  plot for [m in "dop853 dopri5 bulirsch_stoer rk4"] "$out/work_precision.csv" \
    using (strcol(1) eq s && strcol(2) eq m ? \$7 : 1/0):(\$5) with linespoints title m
  set ylabel "median solve time [ms]"
  plot for [m in "dop853 dopri5 bulirsch_stoer rk4"] "$out/work_precision.csv" \
    using (strcol(1) eq s && strcol(2) eq m ? \$7 : 1/0):(\$6) with linespoints title m
}
unset multiplot
EOF

if [ -d $b/python/nhtrack ]; then
  PYTHONPATH=$b/python /usr/bin/python3 bench/python_step.py --markdown > "$out/python_step.md"
fi
/usr/bin/python3 scripts/make_performance.py "$out" > docs/performance.md
echo "wrote docs/performance.md and docs/figures/work_precision.svg"
