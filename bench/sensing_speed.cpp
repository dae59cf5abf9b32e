// Speed of long sampled-data runs (docs/sensing.md, "Speed"): a 1-hour `circle` at 1 kHz on the
// ideal plant, summary only on a 1 s output grid,
//   sensing_off  every sensing and actuator key at its default (target >= 2000x real time);
//   fused        pose: fused and velocity: encoders (4096 counts, 1 mm / 0.2 deg fixes at 50 Hz), Coulomb
//                friction 0.05 N m and viscous 0.01 N m s per wheel (target >= 1000x);
// and on MuJoCo (the shipped model, 1 kHz control) a 60 s `circle` (target >= 100x), beside
// BM_BareMjStep60s: the same model stepped alone by mj_step as often as the loop steps it (60 s
// at the loop's physics step, constant wheel torques), so that the loop's cost over bare
// MuJoCo is their ratio (issue 32's target: the loop at >= 0.9 of bare mj_step).
// Each benchmark is one run per iteration, 5 repetitions, median reported; the counter
// x_real_time is simulated seconds per wall second.
//   build:  cmake -DNHTRACK_BUILD_BENCHMARKS=ON; target nhtrack_bench_sensing
//   run:    build/bench/nhtrack_bench_sensing   (scripts/make_sensing_speed.sh makes the table)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"

#ifdef NHTRACK_HAVE_MUJOCO
#include <mujoco/mujoco.h>
#endif

using namespace nhtrack;

namespace {

Scenario circle(double duration_s, bool sensed, bool mujoco) {
  std::vector<Override> ov;
  auto set = [&](const std::string& s) { ov.push_back(parse_override(s)); };
  set("control.rate_hz=1000");
  set("duration_s=" + std::to_string(duration_s));
  set("output_dt_s=1");
  if (sensed) {
    set("sensing.pose=fused");
    set("sensing.velocity=encoders");
    set("sensing.encoders.counts_per_rev=4096");
    set("sensing.localization.rate_hz=50");
    set("sensing.localization.position_sd_m=0.001");
    set("sensing.localization.heading_sd_rad=0.0035");
    set("actuator.coulomb_friction_n_m=0.05");
    set("actuator.viscous_friction_n_m_s=0.01");
  }
  return load_scenario(std::string(NHTRACK_SOURCE_DIR) + "/scenarios/circle.yaml", ov,
                       mujoco ? "mujoco" : "", [](const std::string&) {});
}

void run(benchmark::State& st, const Scenario& sc) {
  Summary s;
  for (auto _ : st) {
    s = simulate(sc, SimOptions{false}).summary;
    benchmark::DoNotOptimize(s);
  }
  if (s.status != Status::kOk) st.SkipWithError(("run failed: " + s.message).c_str());
  st.counters["x_real_time"] =
      benchmark::Counter(sc.duration_s, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["final_position_error_m"] = s.convergence.final_position_error_m;
}

void BM_Circle1h_SensingOff(benchmark::State& st) { run(st, circle(3600.0, false, false)); }
void BM_Circle1h_FusedEncodersFriction(benchmark::State& st) { run(st, circle(3600.0, true, false)); }
void BM_Circle60s_Mujoco(benchmark::State& st) { run(st, circle(60.0, false, true)); }

#ifdef NHTRACK_HAVE_MUJOCO
// The shipped model alone: load, reset, then mj_step for 60 s of its time step at the loop's
// physics step (the loop keeps the model's step when it divides the 1 ms period), with 0.5 N m
// on every actuator. Loading is outside the timed loop, as the loop's set-up is in its run.
void BM_BareMjStep60s(benchmark::State& st) {
  const Scenario sc = circle(60.0, false, true);
  const std::string path = resolve_model_path(sc.plant);
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  if (!m) {
    st.SkipWithError(err);
    return;
  }
  const double period = 1.0 / sc.control.rate_hz;
  const long substeps = std::max(1L, static_cast<long>(std::ceil(period / m->opt.timestep - 1e-9)));
  m->opt.timestep = period / static_cast<double>(substeps);
  const long steps = std::lround(sc.duration_s / m->opt.timestep);
  mjData* d = mj_makeData(m);
  for (auto _ : st) {
    mj_resetData(m, d);
    for (int i = 0; i < m->nu; ++i) d->ctrl[i] = 0.5;
    for (long k = 0; k < steps; ++k) mj_step(m, d);
    benchmark::DoNotOptimize(d->qpos[0]);
  }
  st.counters["x_real_time"] =
      benchmark::Counter(sc.duration_s, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["steps"] = static_cast<double>(steps);
  mj_deleteData(d);
  mj_deleteModel(m);
}
#endif

double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }
double max_of(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

benchmark::internal::Benchmark* once(benchmark::internal::Benchmark* b) {
  return b->Iterations(1)
      ->Repetitions(5)
      ->ReportAggregatesOnly(true)
      ->ComputeStatistics("min", min_of)
      ->ComputeStatistics("max", max_of)
      ->UseRealTime()
      ->Unit(benchmark::kSecond);
}

}  // namespace

BENCHMARK(BM_Circle1h_SensingOff)->Apply([](auto* b) { once(b); });
BENCHMARK(BM_Circle1h_FusedEncodersFriction)->Apply([](auto* b) { once(b); });
BENCHMARK(BM_Circle60s_Mujoco)->Apply([](auto* b) { once(b); });
#ifdef NHTRACK_HAVE_MUJOCO
BENCHMARK(BM_BareMjStep60s)->Apply([](auto* b) { once(b); });
#endif

BENCHMARK_MAIN();
