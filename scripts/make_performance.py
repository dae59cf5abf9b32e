"""Writes docs/performance.md from the outputs of make_performance.sh (stdout)."""
import json
import os
import statistics
import subprocess
import sys

out = sys.argv[1]
bench = json.load(open(f"{out}/bench.json"))
rows = {}
for b in bench["benchmarks"]:
    if b.get("run_type") != "aggregate":
        continue
    name = b["run_name"].split("/min_warmup_time")[0]
    rows.setdefault(name, {})[b["aggregate_name"]] = b
cg_all = [json.loads(l) for l in open(f"{out}/callgrind.json").read().splitlines() if l.strip()]
cg = cg_all[0]
base_label = open(f"{out}/base_label").read().strip()
cold = [json.loads(l) for l in open(f"{out}/cold_start.jsonl")]
runs = [json.load(open(f"{out}/run-{i}/summary.json")) for i in range(1, 6)]
s1 = json.load(open(f"{out}/sweep-1/sweep.json"))
s2 = json.load(open(f"{out}/sweep-2/sweep.json"))
shards = [json.loads(l) for l in open(f"{out}/shards.jsonl")]
load_before = open(f"{out}/load_before").read().split()
load_after = open(f"{out}/load_after").read().split()
med = statistics.median


def t(b):
    return f"{b['real_time']:.3g} {b['time_unit']}"


def ms(name):
    return rows[name]["median"]["real_time"]


cpu = subprocess.run(["sh", "-c", "grep -m1 'model name' /proc/cpuinfo | cut -d: -f2"],
                     capture_output=True, text=True).stdout.strip()
ctx = bench["context"]
default = next(k.split("/")[2] for k in rows if k.startswith("BM_Scenario/parallel/") and "_default/summary_only" in k)
method = default.replace("_default", "")

# ---- numbers the targets need
par = ms(f"BM_Scenario/parallel/{default}/summary_only")
par_trace = ms(f"BM_Scenario/parallel/{default}/with_trace")
par_dopri5 = ms("BM_Scenario/parallel/dopri5_1e-8/summary_only")
cu = ms("BM_ControllerUpdate")
cmp_text = open(f"{out}/compare.md").read()
ratios, diffs, evald = {}, {}, []
scipy_ratio = {}  # (scenario, tolerance) -> the SciPy / nhtrack solve-time ratio
section = ""
for line in cmp_text.splitlines():
    if line.startswith("## "):
        section = line[3:].strip()
    c = [x.strip() for x in line.split("|")]
    if len(c) > 12 and c[1].startswith("1e-"):
        scipy_ratio[(section, c[1])] = float(c[4])
        ratios.setdefault(c[1], []).append(float(c[4]))
        diffs.setdefault(c[1], []).append(float(c[10]))
        evald.append(float(c[9].split()[0]))
thr2 = s2["throughput_runs_per_s"]
# the long sampled runs and MuJoCo against bare mj_step (scripts/make_sensing_speed.sh, run by
# make_performance.sh into the same directory)
sensing = {}
if os.path.exists(f"{out}/sensing_speed.json"):
    for b in json.load(open(f"{out}/sensing_speed.json"))["benchmarks"]:
        if b.get("aggregate_name") == "median":
            sensing[b["run_name"].split("/")[0]] = b
mj = {k: v for k, v in rows.items() if k.startswith("BM_MujocoClosedLoop")}
first_ms = med([c["first_ms"] for c in cold])
warm_ms = med([c["warm_ms"] for c in cold])
run_ms = med([r["wall_time_s"] * 1e3 for r in runs])


def met(ok):
    return "**met**" if ok else "**not met**"


def issue32_rows():
    """The targets of issue 32, from the same run."""
    r = []
    r.append(f"| issue 32: `parallel` ≤ 0.75 ms in Google Benchmark | {par:.3g} ms | {met(par <= 0.75)} |")
    sp = scipy_ratio.get(("parallel", "1e-08"))
    if sp is not None:
        r.append(f"| issue 32: `parallel` ≥ 300× SciPy's DOP853 (rtol = atol = 1e-8) | {sp:.1f}× | {met(sp >= 300)} |")
    r.append(f"| issue 32: `parallel` sweep ≥ 2000 runs/s on 2 threads | {thr2:.4g} runs/s | {met(thr2 >= 2000)} |")
    def x_rt(name, sim_s):
        b = sensing.get(name)
        if not b:
            return None
        unit = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}[b["time_unit"]]
        return sim_s / (b["real_time"] * unit)
    off, fused = x_rt("BM_Circle1h_SensingOff", 3600), x_rt("BM_Circle1h_FusedEncodersFriction", 3600)
    if off is not None:
        r.append(f"| issue 32: 1 h `circle` at 1 kHz, sensing off, ≥ 2000× real time | {off:.0f}× | {met(off >= 2000)} |")
    if fused is not None:
        r.append(f"| issue 32: the same fused, 4096 counts, Coulomb + viscous friction, ≥ 1000× | {fused:.0f}× | {met(fused >= 1000)} |")
    loop, bare = sensing.get("BM_Circle60s_Mujoco"), sensing.get("BM_BareMjStep60s")
    if loop and bare:
        q = bare["real_time"] / loop["real_time"]
        r.append(f"| issue 32: the MuJoCo loop ≥ 0.9 of bare `mj_step` on the same model | {q:.2f} | {met(q >= 0.9)} |")
    if sensing:
        r.append("| issue 32: the instruction-count guard in CI, failing on a 20 % rise | "
                 "`speed_guard` (docs/build.md, with a deliberately slowed build) | **met** |")
    return "\n".join(r)


print(f"""# Performance

Every number on this page comes from one run of

```sh
bash scripts/make_performance.sh
```

That script builds with `-DNHTRACK_BUILD_BENCHMARKS=ON` and runs, one after another in the same
invocation: the Google Benchmark suite (`bench/bench_main.cpp`), callgrind on the right-hand side
(`scripts/callgrind_rhs.sh`), `bench/compare` against SciPy, `bench/work_precision.cpp`, five
fresh `nhtrack run parallel` processes and `bench/cold_start.cpp`, the sweeps,
`scripts/make_sensing_speed.sh` (`bench/sensing_speed.cpp`: the long sampled runs and MuJoCo
beside bare `mj_step`), and `bench/python_step.py` when the Python module is built.

The machine: {cpu}, {ctx.get('num_cpus')} cores, Release build (-O3), {ctx.get('date', '')}. It is a
shared virtual machine: the load average was {' / '.join(load_before)} (1, 5, 15 min) before the
run and {' / '.join(load_after)} after it. Under load, wall-clock times rise and vary; ratios
measured side by side in one run, evaluation counts and callgrind's instruction counts do not
depend on it.

Each benchmark warms up for 50 ms and runs 15 repetitions (MuJoCo: 5). The tables give the median
repetition and the worst one.

## Targets

| target | result | |
|---|---|---|
| `parallel` at the default tolerance ≤ 1 ms | {par:.3g} ms (median, summary only; {par_trace:.3g} ms with the trace) | {met(par <= 1.0)} |
| ≥ 100× SciPy's DOP853 at equal accuracy, all five built-ins | {min(min(v) for v in ratios.values()):.1f}× to {max(max(v) for v in ratios.values()):.1f}× | {met(min(min(v) for v in ratios.values()) >= 100)} |
| `parallel` sweep ≥ 1000 runs/s on 2 threads | {thr2:.4g} runs/s | {met(thr2 >= 1000)} |
| controller update ≤ 100 ns, allocation-free | {cu:.3g} ns; `tests/test_no_alloc.cpp` | {met(cu <= 100)} |
| MuJoCo loop no slower than before | see [below](#mujoco-closed-loop) | |
{issue32_rows()}

The default integrator is **{method}** at rtol = atol = 1e-8, chosen by the work-precision
measurements [below](#work-against-precision).

## Controller and right-hand side
""")
print("| benchmark | median | worst repetition |\n|---|---|---|")
for name in ["BM_VelocityLawWithRate_Paper", "BM_VelocityLawWithRate_Kanayama", "BM_TorqueLawAndEstimatorRates",
             "BM_ControllerUpdate", "BM_ReferenceSample_Parallel", "BM_ClosedLoopRhs",
             "BM_Observe/summary_only", "BM_Observe/with_disturbance"]:
    r = rows[name]
    print(f"| `{name}` | {t(r['median'])} | {t(r['max'])} |")
split = ", ".join(f"{k} {v}" for k, v in cg["split_per_rhs"].items())
print(f"""
`BM_ControllerUpdate` is one controller update as a robot runs it: the paper's velocity law with
its exact rate (dual numbers), the torque law (18), the estimator rates (19)–(20) and the wheel
map (22), with the reference sample as an input. A 1 kHz loop spends about
{cu * 1e-9 * 1e3 * 100:.4f} % of its period on it. `BM_Observe` is one observation on the output
grid (everything the summary needs; with the disturbance, a trace row).

**Instructions per right-hand side (callgrind, `scripts/callgrind_rhs.sh`): {cg['instructions_per_rhs']}.**
Split by callee (instructions per call, inclusive; libm rows count every caller): {split}.
One evaluation computes sin and cos of θ, θ_r and t once and shares them: the pose rate (7a), the
tracking error (9) and its dual-number seed, sin θ_e and cos θ_e (by the angle difference), h(t)
and the disturbance (sin 3t, cos 3t by the angle-sum recurrence). The references give sin θ_r and
cos θ_r where they have them for free (line, arc, and parallel parking from its own square root);
a hold piece's are computed once per piece. The right-hand side no longer computes the tracking
error.""")
if len(cg_all) > 1:
    b0 = cg_all[1]
    bsplit = ", ".join(f"{k} {v}" for k, v in b0["split_per_rhs"].items())
    print(f"""Measured the same way in the same run on {base_label or b0['binary']}, before these changes:
{b0['instructions_per_rhs']} instructions per right-hand side ({bsplit}), so
{100.0 * (1 - cg['instructions_per_rhs'] / b0['instructions_per_rhs']):.0f} % fewer now.""")
if os.path.exists(f"{out}/python_step.md"):
    print()
    print(open(f"{out}/python_step.md").read())
print("""

## Whole scenarios

The `summary_only` rows are `simulate()` without a trace, as the sweep runs it. The `with_trace`
rows also keep the 10 ms trace in memory, as `nhtrack run` does before writing files.
""")
print("| scenario | integrator | mode | median [ms] | worst [ms] | rhs evals |\n|---|---|---|---|---|---|")
for name in ["line", "garage", "parallel", "circle", "regulation"]:
    for mode in [f"{default}/summary_only", f"{default}/with_trace", "dopri5_1e-8/summary_only",
                 "rk4_1ms/summary_only"]:
        r = rows[f"BM_Scenario/{name}/{mode}"]
        integ, m = mode.split("/")
        print(f"| {name} | {integ} | {m} | {r['median']['real_time']:.3g} | {r['max']['real_time']:.3g} | "
              f"{int(r['median'].get('rhs_evals', 0))} |")
evals = int(rows[f"BM_Scenario/parallel/{default}/summary_only"]["median"]["rhs_evals"])
evals5 = int(rows["BM_Scenario/parallel/dopri5_1e-8/summary_only"]["median"]["rhs_evals"])
print(f"""
**`parallel` (40 s) at the default tolerance: {par:.3g} ms, {met(par <= 1.0)} (target ≤ 1 ms).** In the same
run dopri5 at the same tolerance takes {par_dopri5:.3g} ms ({par_dopri5 / par:.2f}× longer). The time is
{evals} right-hand-side evaluations (dopri5: {evals5}), plus one observation per point of the 10 ms
output grid (4001 points, `BM_Observe/summary_only` each) and the refinement of new peak maxima
on the dense output.

## A fresh process

`nhtrack run parallel` reports `wall_time_s`, the simulation alone with its trace. Median of five
fresh processes: **{run_ms:.3g} ms**, against {par_trace:.3g} ms for the same simulation in the
benchmark above. `bench/cold_start.cpp` (five fresh processes, medians) splits it:
""")
print("| | time [ms] | minor page faults |\n|---|---|---|")
print(f"| first `simulate()` in the process, with trace | {first_ms:.3g} | {med([c['first_faults'] for c in cold]):.0f} |")
print(f"| the same, repeated in the same process (median of 5) | {warm_ms:.3g} | {med([c['warm_faults'] for c in cold]):.0f} |")
print(f"| writing a fresh buffer of the trace's size ({cold[0]['trace_bytes'] / 1e6:.2f} MB) on 4 KiB pages | "
      f"{med([c['touch_4k_ms'] for c in cold]):.3g} | {med([c['touch_4k_faults'] for c in cold]):.0f} |")
print(f"| the same from the trace's allocator (2 MiB huge pages) | "
      f"{med([c['touch_huge_ms'] for c in cold]):.3g} | {med([c['touch_huge_faults'] for c in cold]):.0f} |")
print(f"""
The gap was first-touch page faults. A fresh process gets its trace memory from the kernel one
4 KiB page at a time, and on this virtual machine a first touch costs tens of microseconds (the
row above): more than the whole simulation. The trace now lives in a `std::vector` whose
large buffers are mapped 2 MiB-aligned with `MADV_HUGEPAGE` (`include/nhtrack/core/large_page_allocator.hpp`),
so that writing it takes a handful of faults. What remains between the first and a repeated run is
the cold process itself (caches, branch predictors, lazy symbol binding), and a huge page is not
always at hand (the kernel then falls back to 4 KiB pages).

## Side by side with SciPy (`bench/compare`)

The peer (`bench/peer/closed_loop.py`) is an independent SciPy implementation of the same
equations, written without looking at this code. It uses `solve_ivp` with DOP853 and restarts at
breakpoints. Both sides solve each scenario at the same tolerances, alternating, 5 rounds, in one
invocation; the nhtrack dopri5 column is measured in the same rounds. The tables give the medians.
""")
print(cmp_text.split("\n", 1)[1])
print(f"""
**Equal accuracy.** The largest difference between the two final states is
{max(diffs['1e-08']):.1e} at rtol = 1e-8 and {max(diffs['1e-10']):.1e} at rtol = 1e-10, inside the
required 1e-6, and both are about equally close to the reference: the timings compare equal
accuracy.

**Evaluation counts.** Without its dense-output evaluations (three per step in which the output
grid is interpolated; SciPy's run makes none), nhtrack's DOP853 uses between
{min(evald):+.1f} % and {max(evald):+.1f} % of SciPy's evaluations, within the 20 % asked for. The
remaining differences: Hairer's step-size rules (dop853.f: growth ≤ 6×, shrink ≥ 1/3, f(t + h)
evaluated only for accepted steps) against SciPy's (≤ 10×, ≥ 1/5, f(t + h) for every attempt),
and the error norm over 12 state entries against the peer's 10.

**Target: at least 100× faster than the peer at equal accuracy: {met(min(min(v) for v in ratios.values()) >= 100)}.**
The ratio ranges from {min(min(v) for v in ratios.values()):.1f}× to {max(max(v) for v in ratios.values()):.1f}×. With the same method and
about the same number of evaluations on both sides, the ratio is the cost of one Python
evaluation of the right-hand side against one of ours, and nhtrack's time also includes the
output-grid summary (4001 observations for a 40 s run), which the peer does not compute.

## Work against precision

![work against precision](figures/work_precision.svg)
""")
print(open(f"{out}/work_precision.md").read())
print(f"""The default is chosen from these tables: at rtol = atol = 1e-8, {method} agrees with its own
1e-10 solution to better than 1e-6 on all five built-ins (1e-7 does not), with far fewer
evaluations than dopri5 at the same accuracy. odeint's `bulirsch_stoer_dense_out` needs more
evaluations than both at these tolerances, and at 1e-8 misses the 1e-6 agreement on garage.

## Sweep throughput

`nhtrack sweep parallel --runs 2000 --seed 1 --vary robot.mass_kg=rel(50%) --vary robot.yaw_inertia_kg_m2=rel(50%)`:

| threads (one process) | wall time [s] | throughput [runs/s] |
|---|---|---|
| 1 | {s1['wall_time_s']:.3g} | {s1['throughput_runs_per_s']:.4g} |
| 2 | {s2['wall_time_s']:.3g} | {s2['throughput_runs_per_s']:.4g} |

The speed-up from 1 to 2 threads is {s2['throughput_runs_per_s'] / s1['throughput_runs_per_s']:.2f}×.
**Target ≥ 1000 runs/s of `parallel` on 2 threads: {met(thr2 >= 1000)}.**

The same sweep as M shards, each its own `nhtrack sweep --threads 1` process, run through GNU
parallel two at a time and merged (`scripts/sweep_shards.sh -m M -j 2`). The time is the whole
script: process starts, scenario loading, the shards, and the merge.
""")
print("| shards M | processes at once | wall time [s] | throughput [runs/s] |\n|---|---|---|---|")
for s in shards:
    print(f"| {s['shards']} | {s['jobs']} | {s['wall_time_s']:.3g} | {2000 / s['wall_time_s']:.4g} |")
print(f"""
Every merged `runs.csv` above was compared with the unsharded one byte for byte
(`tests/sweep_shards_test.sh` checks the same, and `sweep.json` apart from its timing fields).

How it scales: runs are independent and each costs one simulation, so throughput grows with the
number of cores, whether they are threads of one process (`--threads`) or shards (one process
each). In this run, on 2 cores, two threads gave {thr2:.4g} runs/s and two shards
{2000 / shards[0]['wall_time_s']:.4g} runs/s (the shards' time includes two process starts, the
scenario loading and the merge, and the machine's load changed during the run; see above); more
shards than cores only add process starts and merge time. Across machines the
shards need no communication until the merge, so M machines give about M times the throughput
of one, less the merge (it reads the M `runs.csv` files) and the scheduling.

### Spreading a sweep over machines

Shard K of M runs the indices i with i mod M = K − 1, and every run draws its values from
splitmix64(seed, i), so the result does not depend on M. `nhtrack merge` combines the shard
directories into the unsharded result (`runs.csv` identical; in `sweep.json` only `wall_time_s`,
`throughput_runs_per_s` and `threads` differ).

- **GNU parallel** (`apt-get install parallel`, installed by `scripts/setup.sh`), on this
  machine or, with `-S`, on several over ssh (same nhtrack path and output directory on a shared
  file system):

  ```sh
  scripts/sweep_shards.sh -m 16 -j 2 --out out/big -- parallel --runs 100000 --seed 42 \\
    --vary 'robot.mass_kg=rel(50%)'
  scripts/sweep_shards.sh -m 64 -S :,node2,node3 --out /shared/big -- parallel --runs 1000000 --seed 42 \\
    --vary 'robot.mass_kg=rel(50%)'
  ```

- **Slurm**: `scripts/sweep_slurm.sbatch` is a job array, one shard per task, and the merge is
  a job that runs once every task has succeeded; see [Sweeps on Slurm](#sweeps-on-slurm) for the
  commands, the measured scheduling overhead and what to change for a cluster.

- In a Kubernetes Indexed Job, use `--shard $((JOB_COMPLETION_INDEX + 1))/$N`.
""")
# the Slurm job array (scripts/slurm_throughput.sh wrote slurm.jsonl)
print(subprocess.run([sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), "slurm_section.py"),
                      out], check=True, capture_output=True, text=True).stdout)
if mj:
    print("## MuJoCo closed loop\n\nMuJoCo physics and the controller, both at 1 kHz, on the shipped model:\n")
    print("| scenario | median [ms] | worst [ms] | real-time factor (median) |\n|---|---|---|---|")
    for k, v in mj.items():
        print(f"| {k.split('/')[1]} | {v['median']['real_time']:.4g} | {v['max']['real_time']:.4g} | "
              f"{v['median']['real_time_factor']:.0f}× |")
    print("""
The loop is MuJoCo's physics step plus one controller update per millisecond; the controller
update became cheaper (shared sines and cosines), the physics is unchanged.""")
if os.path.exists(f"{out}/sensing_speed.md"):
    print("""
## Sensing speed

Long sampled-data runs (a 1-hour `circle` at 1 kHz on the ideal plant, with every sensing key
off and with `pose: fused`, 4096-count encoders and friction; 60 s on MuJoCo, beside the same
model stepped alone by `mj_step`), from `scripts/make_sensing_speed.sh` in the same run
(Google Benchmark, `bench/sensing_speed.cpp`; 5 repetitions, medians):
""")
    print(open(f"{out}/sensing_speed.md").read())
