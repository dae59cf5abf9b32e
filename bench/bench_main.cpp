// Google Benchmark suite. Every benchmark warms up, runs 15 repetitions, and reports the
// median and the worst repetition ("max").
//   build:  bash scripts/setup.sh -DNHTRACK_BUILD_BENCHMARKS=ON
//   run:    build/bench/nhtrack_bench
#include <benchmark/benchmark.h>

#include <algorithm>

#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/closed_loop.hpp"
#include "nhtrack/sim/simulator.hpp"

using namespace nhtrack;

namespace {

Scenario builtin(const std::string& name) {
  return load_scenario_file(std::string(NHTRACK_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
}

double max_of(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

benchmark::internal::Benchmark* stats(benchmark::internal::Benchmark* b) {
  return b->MinWarmUpTime(0.05)
      ->Repetitions(15)
      ->ReportAggregatesOnly(true)
      ->ComputeStatistics("max", max_of);
}

// a representative instant of the parallel-parking run (t = 3 s, off the reference)
struct Instant {
  ClosedLoop loop{builtin("parallel")};
  State s = loop.initial_state();
  double t = 3.0;
  ReferenceSample ref = loop.reference().sample(3.0);
  Instant() {
    s[3] = 0.4;
    s[4] = -0.2;
    s[5] = 3.0;
    s[6] = 2.0;
  }
};

void BM_VelocityLawWithRate_Paper(benchmark::State& st) {
  Instant in;
  VelocityCommand cmd;
  for (auto _ : st) {
    compute(in.loop.velocity_controller(), in.t, {in.s[0], in.s[1], in.s[2]}, {in.s[3], in.s[4]},
            in.ref, cmd);
    benchmark::DoNotOptimize(cmd);
  }
}

void BM_VelocityLawWithRate_Kanayama(benchmark::State& st) {
  Instant in;
  const VelocityController k = KanayamaVelocityController(KanayamaControllerParams{});
  VelocityCommand cmd;
  for (auto _ : st) {
    compute(k, in.t, {in.s[0], in.s[1], in.s[2]}, {in.s[3], in.s[4]}, in.ref, cmd);
    benchmark::DoNotOptimize(cmd);
  }
}

void BM_TorqueLawAndEstimatorRates(benchmark::State& st) {
  Instant in;
  VelocityCommand cmd{0.3, 0.1, 0.5, -0.2};
  TorqueOutput out;
  const Vec4 th(3, 2, 0, 0);
  const Vec3 tm(0.1, 0.2, 0.3);
  for (auto _ : st) {
    in.loop.torque_controller().compute({in.s[3], in.s[4]}, cmd, th, tm, out);
    benchmark::DoNotOptimize(out);
  }
}

// one controller update: the velocity law with its exact rate, the torque law, the estimator
// rates and the wheel map (the reference sample is an input, as from a planner)
void BM_ControllerUpdate(benchmark::State& st) {
  Instant in;
  VelocityCommand cmd;
  TorqueOutput out;
  double t = in.t;
  for (auto _ : st) {
    compute(in.loop.velocity_controller(), t, {in.s[0], in.s[1], in.s[2]}, {in.s[3], in.s[4]},
            in.ref, cmd);
    in.loop.torque_controller().compute({in.s[3], in.s[4]}, cmd, Vec4(in.s[5], in.s[6], 0, 0),
                                        Vec3(in.s[9], in.s[10], in.s[11]), out);
    const WheelTorques w = wheel_torques_from_generalized(in.loop.scenario().robot, out.tau_bar);
    benchmark::DoNotOptimize(w);
    t += 1e-9;
  }
}

// the parallel-parking reference sample with its exact rates (dual numbers)
void BM_ReferenceSample_Parallel(benchmark::State& st) {
  Instant in;
  double t = in.t;
  for (auto _ : st) {
    const ReferenceSample r = in.loop.reference().sample(t, 0);
    benchmark::DoNotOptimize(r);
    t += 1e-9;
  }
}

void BM_ClosedLoopRhs(benchmark::State& st) {
  Instant in;
  State ds{};
  for (auto _ : st) {
    in.loop.rhs(in.s, ds, in.t);
    benchmark::DoNotOptimize(ds);
  }
}

void BM_Scenario(benchmark::State& st, const std::string& name, bool rk4, bool trace) {
  Scenario sc = builtin(name);
  if (rk4) {
    sc.integrator.kind = IntegratorKind::kRk4;
    sc.integrator.step_s = 1e-3;
  }
  long evals = 0;
  for (auto _ : st) {
    const SimResult r = simulate(sc, {trace});
    evals = r.summary.integrator.rhs_evals;
    benchmark::DoNotOptimize(r.summary.final_state);
  }
  st.counters["rhs_evals"] = static_cast<double>(evals);
  st.counters["sim_s_per_s"] =
      benchmark::Counter(sc.duration_s, benchmark::Counter::kIsIterationInvariantRate);
}

// the MuJoCo closed loop at 1 kHz physics and control: simulated seconds per wall second
void BM_MujocoClosedLoop(benchmark::State& st, const std::string& name) {
  std::vector<Override> ov = {{"plant.type", "mujoco"}, {"control.rate_hz", "1000"}};
  const Scenario sc = load_scenario_file(
      std::string(NHTRACK_SOURCE_DIR) + "/scenarios/" + name + ".yaml", ov);
  for (auto _ : st) {
    const SimResult r = simulate(sc, {false});
    benchmark::DoNotOptimize(r.summary.final_state);
  }
  st.counters["real_time_factor"] =
      benchmark::Counter(sc.duration_s, benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_VelocityLawWithRate_Paper)->Apply([](auto* b) { stats(b); });
BENCHMARK(BM_VelocityLawWithRate_Kanayama)->Apply([](auto* b) { stats(b); });
BENCHMARK(BM_TorqueLawAndEstimatorRates)->Apply([](auto* b) { stats(b); });
BENCHMARK(BM_ControllerUpdate)->Apply([](auto* b) { stats(b); });
BENCHMARK(BM_ReferenceSample_Parallel)->Apply([](auto* b) { stats(b); });
BENCHMARK(BM_ClosedLoopRhs)->Apply([](auto* b) { stats(b); });

int main(int argc, char** argv) {
  for (const char* name : {"line", "garage", "parallel", "circle", "regulation"}) {
    for (int mode = 0; mode < 3; ++mode) {
      const bool rk4 = mode == 2, trace = mode == 1;
      const std::string label = std::string("BM_Scenario/") + name +
                                (mode == 0 ? "/dopri5_default/summary_only"
                                 : mode == 1 ? "/dopri5_default/with_trace"
                                             : "/rk4_1ms/summary_only");
      stats(benchmark::RegisterBenchmark(label.c_str(), BM_Scenario, name, rk4, trace))
          ->Unit(benchmark::kMillisecond);
    }
  }
  if (have_mujoco()) {
    for (const char* name : {"circle", "parallel"})
      benchmark::RegisterBenchmark((std::string("BM_MujocoClosedLoop/") + name).c_str(),
                                   BM_MujocoClosedLoop, name)
          ->MinWarmUpTime(0.05)
          ->Repetitions(5)
          ->ReportAggregatesOnly(true)
          ->ComputeStatistics("max", max_of)
          ->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
