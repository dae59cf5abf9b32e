#!/usr/bin/env bash
# Regenerates the speed table of docs/sensing.md ("Speed") and docs/performance.md ("Sensing
# speed"): builds bench/sensing_speed.cpp (Google Benchmark) in BUILD_DIR, runs it (one run per
# iteration, 5 repetitions) and prints a Markdown table of the medians and the ratios to real
# time against the issue's targets, with the machine's load before and after.
# usage: bash scripts/make_sensing_speed.sh [BUILD_DIR] [extra benchmark flags, e.g. --benchmark_filter=...]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
cmake -S . -B "$build" -DNHTRACK_BUILD_BENCHMARKS=ON > /dev/null
CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD} cmake --build "$build" -j2 --target nhtrack_bench_sensing > /dev/null
out=${NHTRACK_BENCH_JSON:-$(mktemp)}  # NHTRACK_BENCH_JSON=FILE keeps the raw results
[ -n "${NHTRACK_BENCH_JSON:-}" ] || trap 'rm -f "$out"' EXIT
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
"$build/bench/nhtrack_bench_sensing" --benchmark_format=json --benchmark_out="$out" \
  --benchmark_out_format=json "$@" > /dev/null
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
/usr/bin/python3 - "$out" "$load_before" "$load_after" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
rows = {}
for b in d["benchmarks"]:
    if b.get("aggregate_name") in ("median", "max", "min"):
        rows.setdefault(b["run_name"].split("/")[0], {})[b["aggregate_name"]] = b
spec = {
    "BM_Circle1h_SensingOff": ("1 h `circle`, ideal plant, 1 kHz, every sensing key off", 3600, 2000),
    "BM_Circle1h_FusedEncodersFriction": ("1 h `circle`, ideal plant, 1 kHz, `pose: fused`, 4096-count encoders, Coulomb 0.05 N m + viscous 0.01 N m s", 3600, 1000),
    "BM_Circle60s_Mujoco": ("60 s `circle`, MuJoCo (shipped model), 1 kHz", 60, 100),
    "BM_BareMjStep60s": ("60 s of the same model stepped alone by `mj_step` (no controller, no sensing)", 60, None),
}
print(f"{d['context']['num_cpus']} CPUs, {d['context']['date']}; load average {sys.argv[2]} before, {sys.argv[3]} after")
print()
print("| run (summary only, 1 s output grid) | median wall time | fastest / slowest of 5 | median CPU time | × real time (median wall; CPU) | target | |")
print("|---|---|---|---|---|---|---|")
for name, (label, sim_s, target) in spec.items():
    r = rows.get(name)
    if not r:
        continue
    unit = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}[r["median"]["time_unit"]]
    med = r["median"]["real_time"] * unit
    lo = r.get("min", r["median"])["real_time"] * unit
    hi = r.get("max", r["median"])["real_time"] * unit
    cpu = r["median"]["cpu_time"] * unit
    ratio = sim_s / med
    if target is None:
        print(f"| {label} | {med:.3f} s | {lo:.3f} / {hi:.3f} s | {cpu:.3f} s | {ratio:.0f}×; {sim_s / cpu:.0f}× | | |")
        continue
    ok = "**met**" if ratio >= target else "**not met**"
    print(f"| {label} | {med:.3f} s | {lo:.3f} / {hi:.3f} s | {cpu:.3f} s | {ratio:.0f}×; {sim_s / cpu:.0f}× | ≥ {target}× | {ok} |")
loop, bare = rows.get("BM_Circle60s_Mujoco"), rows.get("BM_BareMjStep60s")
if loop and bare:
    r_wall = bare["median"]["real_time"] / loop["median"]["real_time"]
    r_cpu = bare["median"]["cpu_time"] / loop["median"]["cpu_time"]
    ok = "**met**" if r_wall >= 0.9 else "**not met**"
    print()
    print(f"The MuJoCo loop runs at {r_wall:.2f} of bare `mj_step`'s speed on the same model (median wall "
          f"times; {r_cpu:.2f} by CPU time), against issue 32's target of ≥ 0.9: {ok}.")
PY
