// Google Benchmark suite. Every benchmark warms up, runs 15 repetitions, and reports the
// median and the worst repetition ("max"). BM_Scenario runs each built-in with the default
// integrator (summary only, and with the trace), with dopri5 at the same tolerance, and with
// RK4 at 1 ms.
//   build:  bash scripts/setup.sh -DNHTRACK_BUILD_BENCHMARKS=ON
//   run:    build/bench/nhtrack_bench
#include <benchmark/benchmark.h>

#include <muParser.h>

#include <algorithm>
#include <cmath>

#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/reference/expression.hpp"
#include "nhtrack/reference/samples.hpp"
#include "nhtrack/reference/waypoints.hpp"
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
  const Vec4 tm(0.1, 0.2, 0.3, 0.0);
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
                                        Vec4(in.s[9], in.s[10], in.s[11], in.s[12]), out);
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

// --- user references (issue 9) ---------------------------------------------------------
// The circle of scenarios/circle.yaml three ways: built in, as an expression, and as 10^4
// samples over [0, 30.5] s; and the figure-eight as an expression and as samples at 20 Hz.
const char* const kCircleX = "5*sin(0.2*t)";
const char* const kCircleY = "-5*cos(0.2*t)";

ReferenceSpec expression_spec(const std::string& x, const std::string& y) {
  ReferenceSpec r;
  r.kind = ReferenceKind::kExpression;
  r.expression = {x, y, {}, false};
  r.expression_curve = ExpressionCurve::compile(r.expression, INFINITY, "reference");
  return r;
}

ReferenceSpec circle_samples_spec(std::size_t rows) {
  SampleTable tab;
  for (std::size_t i = 0; i < rows; ++i) {
    const double t = 30.5 * static_cast<double>(i) / static_cast<double>(rows - 1);
    tab.t_s.push_back(t);
    tab.x_m.push_back(5 * std::sin(0.2 * t));
    tab.y_m.push_back(-5 * std::cos(0.2 * t));
  }
  ReferenceSpec r;
  r.kind = ReferenceKind::kSamples;
  r.samples.file = "(circle, in memory)";
  r.samples_curve = SampledCurve::fit(tab, r.samples);
  return r;
}

Scenario with_reference(const std::string& base, ReferenceSpec ref) {
  Scenario sc = builtin(base);
  sc.reference = std::move(ref);
  return sc;
}

void BM_ReferenceSample(benchmark::State& st, const Reference& ref) {
  double t = 3.0;
  const std::size_t k = ref.piece_at(t);
  for (auto _ : st) {
    const ReferenceSample r = ref.sample(t, k);
    benchmark::DoNotOptimize(r);
    t += 1e-7;
  }
}

// muparser evaluating the eight derivative strings of the figure-eight (one parser, one
// thread: its Eval is not safe to share), with the same kinematics, for comparison
void BM_ReferenceSample_FigureEightMuparser(benchmark::State& st) {
  mu::Parser p;
  double tv = 3.0;
  p.DefineVar("t", &tv);
  p.SetExpr(
      "2*sin(t/2), cos(t/2), -0.5*sin(t/2), -0.25*cos(t/2), sin(t), cos(t), -sin(t), -cos(t)");
  int n = 0;
  for (auto _ : st) {
    const double* d = p.Eval(n);
    const double vv = d[1] * d[1] + d[5] * d[5], v = std::sqrt(vv);
    const double c1 = d[1] * d[6] - d[5] * d[2], d1 = d[1] * d[2] + d[5] * d[6];
    const double c2 = d[1] * d[7] - d[5] * d[3];
    ReferenceSample r{d[0], d[4], std::atan2(d[5], d[1]), v, c1 / vv, d1 / v,
                      c2 / vv - 2 * c1 * d1 / (vv * vv)};
    benchmark::DoNotOptimize(r);
    tv += 1e-7;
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

void BM_CustomScenario(benchmark::State& st, const Scenario& sc) {
  long evals = 0;
  for (auto _ : st) {
    const SimResult r = simulate(sc, {false});
    evals = r.summary.integrator.rhs_evals;
    benchmark::DoNotOptimize(r.summary.final_state);
  }
  st.counters["rhs_evals"] = static_cast<double>(evals);
}

// one observation on the output grid: without the disturbance (summary only) and with it
// (a trace row)
void BM_Observe(benchmark::State& st, bool with_disturbance) {
  Instant in;
  double t = in.t;
  for (auto _ : st) {
    const Observation o = in.loop.observe(in.s, t, with_disturbance);
    benchmark::DoNotOptimize(o);
    t += 1e-9;
  }
}

// method: "" = the scenario's (the default), else dopri5 or rk4 (1 ms)
void BM_Scenario(benchmark::State& st, const std::string& name, const std::string& method,
                 bool trace) {
  Scenario sc = builtin(name);
  if (method == "rk4") {
    sc.integrator.kind = IntegratorKind::kRk4;
    sc.integrator.step_s = 1e-3;
  } else if (method == "dopri5") {
    sc.integrator.kind = IntegratorKind::kDopri5;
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
BENCHMARK_CAPTURE(BM_Observe, summary_only, false)->Apply([](auto* b) { stats(b); });
BENCHMARK_CAPTURE(BM_Observe, with_disturbance, true)->Apply([](auto* b) { stats(b); });

// Set-up: a built-in read from its YAML file and validated, and its reference built (parsing,
// expression compilation, fitting, planning: the COLD group's code, CMakeLists.txt)
void BM_LoadAndBuild(benchmark::State& st, const std::string& name) {
  for (auto _ : st) {
    const Scenario sc = builtin(name);
    const Reference ref = sc.build_reference();
    benchmark::DoNotOptimize(&ref);
  }
}

int main(int argc, char** argv) {
  const std::string def = to_string(IntegratorOptions{}.kind);
  for (const char* name : {"line", "garage", "parallel", "circle", "regulation"}) {
    for (int mode = 0; mode < 4; ++mode) {
      const bool trace = mode == 1;
      const std::string method = mode == 2 ? "dopri5" : mode == 3 ? "rk4" : "";
      const std::string label = std::string("BM_Scenario/") + name +
                                (mode == 0   ? "/" + def + "_default/summary_only"
                                 : mode == 1 ? "/" + def + "_default/with_trace"
                                 : mode == 2 ? std::string("/dopri5_1e-8/summary_only")
                                             : std::string("/rk4_1ms/summary_only"));
      stats(benchmark::RegisterBenchmark(label.c_str(), BM_Scenario, name, method, trace))
          ->Unit(benchmark::kMillisecond);
    }
  }
  for (const char* name : {"circle", "figure_eight", "waypoints_loop", "park_parallel", "park_slot"})
    stats(benchmark::RegisterBenchmark((std::string("BM_LoadAndBuild/") + name).c_str(),
                                       BM_LoadAndBuild, std::string(name)))
        ->Unit(benchmark::kMillisecond);
  // user references against the built-in circle, the default integrator and tolerance
  {
    static const Scenario circle = builtin("circle");
    static const Scenario circle_expr =
        with_reference("circle", expression_spec(kCircleX, kCircleY));
    static const Scenario circle_samples = with_reference("circle", circle_samples_spec(10000));
    static const Scenario eight = builtin("figure_eight");
    static const Scenario eight_samples = load_scenario_file(
        std::string(NHTRACK_SOURCE_DIR) + "/tests/data/figure_eight_samples.yaml");
    static const Scenario loop = builtin("waypoints_loop");
    const std::pair<const char*, const Scenario*> runs[] = {
        {"BM_Reference/circle/builtin", &circle},
        {"BM_Reference/circle/expression", &circle_expr},
        {"BM_Reference/circle/samples_10000_rows", &circle_samples},
        {"BM_Reference/figure_eight_60s/expression", &eight},
        {"BM_Reference/figure_eight_60s/samples_20hz", &eight_samples},
        {"BM_Reference/waypoints_loop_40s/waypoints", &loop}};
    for (const auto& [label, sc] : runs)
      stats(benchmark::RegisterBenchmark(label, BM_CustomScenario, *sc))
          ->Unit(benchmark::kMillisecond);
    static const Reference refs[] = {circle.reference.build(), circle_expr.reference.build(),
                                     circle_samples.reference.build(), eight.reference.build(),
                                     loop.reference.build()};
    const char* names[] = {"circle/builtin", "circle/expression", "circle/samples_10000_rows",
                           "figure_eight/expression", "waypoints_loop/waypoints"};
    for (int i = 0; i < 5; ++i)
      stats(benchmark::RegisterBenchmark((std::string("BM_ReferenceSample/") + names[i]).c_str(),
                                         BM_ReferenceSample, refs[i]));
    stats(benchmark::RegisterBenchmark("BM_ReferenceSample/figure_eight/muparser",
                                       BM_ReferenceSample_FigureEightMuparser));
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
