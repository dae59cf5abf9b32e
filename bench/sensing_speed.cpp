// Speed of long sampled-data runs (docs/sensing.md, "Speed"): a 1-hour `circle` at 1 kHz on the
// ideal plant, summary only on a 1 s output grid,
//   sensing_off  every sensing and actuator key at its default (target >= 2000x real time);
//   fused        pose: fused and velocity: encoders (4096 counts, 1 mm / 0.2 deg fixes at 50 Hz), Coulomb
//                friction 0.05 N m and viscous 0.01 N m s per wheel (target >= 1000x);
// and on MuJoCo (the shipped model, 1 kHz control) a 60 s `circle` (target >= 100x).
// Each benchmark is one run per iteration, 5 repetitions, median reported; the counter
// x_real_time is simulated seconds per wall second.
//   build:  cmake -DNHTRACK_BUILD_BENCHMARKS=ON; target nhtrack_bench_sensing
//   run:    build/bench/nhtrack_bench_sensing   (scripts/make_sensing_speed.sh makes the table)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <vector>

#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"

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

BENCHMARK_MAIN();
