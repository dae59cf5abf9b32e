#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <regex>

#include "nhtrack/core/error.hpp"
#include "nhtrack/io/output.hpp"
#include "nhtrack/sim/integrator.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

// x' = A x, A = [[-0.5, 2], [-2, -0.5]]: x(t) = e^{-t/2} R(-2t) x0
using S2 = std::array<double, 2>;
struct Linear {
  long evals = 0;
  void operator()(const S2& x, S2& dx, double) {
    ++evals;
    dx[0] = -0.5 * x[0] + 2.0 * x[1];
    dx[1] = -2.0 * x[0] - 0.5 * x[1];
  }
};
S2 exact(double t) {
  const double k = std::exp(-0.5 * t);
  return {k * std::cos(2 * t), -k * std::sin(2 * t)};
}

double linear_error(const IntegratorOptions& o, double t_end, double* worst_dense = nullptr) {
  Linear sys;
  S2 x = exact(0.0);
  double worst = 0;
  const auto r = integrate_interval(o, sys, x, 0.0, t_end, 1'000'000,
                                    [&](double t0, double t1, const S2&, auto&& at) {
                                      S2 mid;
                                      const double tm = 0.5 * (t0 + t1);
                                      at(tm, mid);
                                      const S2 ex = exact(tm);
                                      worst = std::max({worst, std::abs(mid[0] - ex[0]),
                                                        std::abs(mid[1] - ex[1])});
                                      return true;
                                    });
  EXPECT_EQ(r.kind, IntervalOutcome::kDone);
  if (worst_dense) *worst_dense = worst;
  const S2 ex = exact(t_end);
  return std::max(std::abs(x[0] - ex[0]), std::abs(x[1] - ex[1]));
}

}  // namespace

TEST(Integrators, Dopri5MatchesTheAnalyticSolution) {
  IntegratorOptions o;
  double dense = 0;
  for (double tol : {1e-6, 1e-9, 1e-12}) {
    o.rtol = o.atol = tol;
    const double err = linear_error(o, 7.3, &dense);
    EXPECT_LT(err, 20 * tol) << tol;
    EXPECT_LT(dense, 200 * tol) << tol;
  }
}

TEST(Integrators, Dop853MatchesTheAnalyticSolution) {
  IntegratorOptions o;
  o.kind = IntegratorKind::kDop853;
  double dense = 0;
  for (double tol : {1e-6, 1e-9, 1e-12}) {
    o.rtol = o.atol = tol;
    const double err = linear_error(o, 7.3, &dense);
    EXPECT_LT(err, 20 * tol) << tol;
    EXPECT_LT(dense, 20 * tol) << tol;
  }
}

TEST(Integrators, Rk4MatchesTheAnalyticSolutionWithFourthOrder) {
  IntegratorOptions o;
  o.kind = IntegratorKind::kRk4;
  o.step_s = 0.02;
  const double e1 = linear_error(o, 7.3);
  o.step_s = 0.01;
  double dense = 0;
  const double e2 = linear_error(o, 7.3, &dense);
  EXPECT_LT(e2, 1e-7);
  EXPECT_LT(dense, 1e-7);
  EXPECT_GT(e1 / e2, 13.0);  // 2^4 = 16
  EXPECT_LT(e1 / e2, 19.0);
}

TEST(Integrators, LandsExactlyOnTheIntervalEnd) {
  for (IntegratorKind k : {IntegratorKind::kDopri5, IntegratorKind::kDop853, IntegratorKind::kRk4}) {
    IntegratorOptions o;
    o.kind = k;
    o.step_s = 0.003;
    Linear sys;
    S2 x = exact(0.0);
    double last = 0;
    integrate_interval(o, sys, x, 0.0, 1.2345, 1'000'000,
                       [&](double, double t1, const S2&, auto&&) {
                         EXPECT_LE(t1, 1.2345);
                         last = t1;
                         return true;
                       });
    EXPECT_NEAR(last, 1.2345, 1e-12);
  }
}

// The step budget's projection (integrator.hpp): rk4 with h = 2^-10 s, so every time is exact.
// After the first window of 100 000 steps (t = 100 001 h), N_used + (t_end - t) / h is compared
// with max_steps; 290 s need 296 960 steps in all.
TEST(Integrators, StepBudgetProjectsTheStepsLeft) {
  IntegratorOptions o;
  o.kind = IntegratorKind::kRk4;
  o.step_s = 1.0 / 1024;
  auto run = [&](long max_steps, double t_end) {
    Linear sys;
    S2 x = exact(0.0);
    StepBudget budget(max_steps, t_end);
    const IntervalOutcome r =
        integrate_interval(o, sys, x, 0.0, t_end, budget, [](double, double, const S2&, auto&&) { return true; });
    return std::make_pair(r, budget.used());
  };
  // fits exactly (296 960 <= 296 960): never stopped early
  auto [fits, n_fits] = run(296'960, 290.0);
  EXPECT_EQ(fits.kind, IntervalOutcome::kDone) << fits.message;
  EXPECT_EQ(n_fits, 296'960);
  // one step short: stopped at the first window's end, not at the budget
  auto [short_by_one, n_short] = run(296'959, 290.0);
  EXPECT_EQ(short_by_one.kind, IntervalOutcome::kFailed);
  EXPECT_EQ(n_short, 100'001);
  EXPECT_EQ(short_by_one.message,
            "integrator.max_steps (296959) would be exceeded: at t = 97.6572265625 s the last 100000 "
            "steps were 0.000977 s each, and the 192.343 s left need about 1.97e+05 more (stiff or "
            "diverging dynamics)");
  // without projection (t_end = inf) the same budget runs out at its end
  StepBudget plain(296'959, std::numeric_limits<double>::infinity());
  Linear sys;
  S2 x = exact(0.0);
  const IntervalOutcome r =
      integrate_interval(o, sys, x, 0.0, 290.0, plain, [](double, double, const S2&, auto&&) { return true; });
  EXPECT_EQ(r.kind, IntervalOutcome::kFailed);
  EXPECT_EQ(r.message, "exceeded integrator.max_steps at t = 290 s");
}

// A loop that cannot finish stops within a few windows, on the continuous simulator and on the
// sampled-data loop (it used to take 20 million steps, 30 s of CPU for figure_eight at 10 Hz).
TEST(Simulator, ARunThatCannotFinishStopsEarly) {
  Scenario fe = test::builtin("figure_eight");
  fe.control.rate_hz = 10;
  fe.control.estimator_update = EstimatorUpdate::kEuler;
  Scenario huge = test::builtin("circle");
  huge.disturbance.amplitude = 1e9;
  huge.integrator.max_steps = 1'000'000;  // the same early stop, sooner
  for (const Scenario* sc : {&fe, &huge}) {
    const SimResult r = simulate(*sc, {false});
    EXPECT_EQ(r.summary.status, Status::kStepLimit) << sc->name;
    EXPECT_NE(r.summary.message.find("integrator.max_steps (" +
                                     std::to_string(sc->integrator.max_steps) +
                                     ") would be exceeded: at t = "),
              std::string::npos)
        << r.summary.message;
    EXPECT_LE(r.summary.integrator.steps, 10 * StepBudget::kWindow) << sc->name;
    EXPECT_LT(r.summary.t_end, sc->duration_s) << sc->name;
  }
}

TEST(Simulator, AllBuiltinScenariosRunToCompletion) {
  for (const auto& name : test::continuous_builtins()) {
    const SimResult r = simulate(test::builtin(name));
    EXPECT_EQ(r.summary.status, Status::kOk) << name << ": " << r.summary.message;
    EXPECT_DOUBLE_EQ(r.summary.t_end, test::builtin(name).duration_s) << name;
    // the grid points k * 0.01 <= T, and T itself when it is off the grid (duration_s: auto)
    const double cells = r.summary.t_end / 0.01;
    const bool on_grid = std::abs(cells - std::round(cells)) < 1e-9;
    EXPECT_EQ(r.trace.size(), static_cast<std::size_t>(std::floor(cells + 1e-9)) + (on_grid ? 1 : 2))
        << name;
    EXPECT_GT(r.summary.integrator.steps, 50);
    const IntegratorStats& is = r.summary.integrator;
    if (test::builtin(name).build_reference().has_speed_profile()) {
      EXPECT_EQ(is.name, "dopri5") << name;
      // 6 evaluations per step (first same as last), 7 for a step after a restart or rejection
      EXPECT_GE(is.rhs_evals, 6 * is.steps) << name;
      EXPECT_LE(is.rhs_evals, 8 * is.steps) << name;
      EXPECT_EQ(is.dense_rhs_evals, 0) << name;
      continue;
    }
    EXPECT_EQ(is.name, "dop853") << name;
    // 12 evaluations per accepted step and 11 per rejected one, 3 more per step where the dense
    // output is used
    EXPECT_GE(is.rhs_evals - is.dense_rhs_evals, 12 * is.steps);
    EXPECT_LE(is.rhs_evals - is.dense_rhs_evals, 20 * is.steps);
    EXPECT_LE(is.dense_rhs_evals, 3 * is.steps);
    EXPECT_GE(is.dense_rhs_evals, 3 * is.steps / 2);  // most steps hold output-grid points
  }
}

// stated bound: final states of dopri5 (default tolerance) and RK4 at 1 ms agree to 1e-5
// absolute (relative for entries larger than 1)
TEST(Simulator, AdaptiveAndRk4AgreeOnEveryScenario) {
  for (const auto& name : test::continuous_builtins()) {
    Scenario sc = test::builtin(name);
    const SimResult a = simulate(sc, {false});
    sc.integrator.kind = IntegratorKind::kRk4;
    sc.integrator.step_s = 1e-3;
    const SimResult b = simulate(sc, {false});
    for (std::size_t i = 0; i < kStateSize; ++i)
      EXPECT_NEAR(a.summary.final_state[i], b.summary.final_state[i],
                  1e-5 * std::max(1.0, std::abs(a.summary.final_state[i])))
          << name << " " << state_name(i);
  }
}

// The parking built-ins (issue 10) switch on state-dependent surfaces that no integrator here
// locates: the projection of (19) (the rate of M_hat, I_hat is discontinuous where an estimate
// reaches its bound; the files start on the lower face, M_hat = I_hat = 0) and the polar law's
// regularization zone (rho = rho0, 2 rho0: x2* is C^2 there, so the rate x2*_dot that the torque
// law uses is only C^1). Their time switches are breakpoints (the speed profile's kinks, the
// hand-over's blend start and end), and without the two state switches (final_approach none,
// projection off) they meet the 1e-6 below (measured 1.1e-7). With them (and, on dock, the
// polar law's auto direction, which flips where x_e = 0) the default tolerance is measured up
// to 3.7e-6 (dock, dopri5) from the tight one: these scenarios get 1e-5; every other scenario
// keeps 1e-6.
double agreement_bound(const std::string& name) {
  return name == "park_parallel" || name == "park_garage" || name == "dock" ? 1e-5 : 1e-6;
}

// for the default method and for dopri5 (the default before dop853)
TEST(Simulator, DefaultToleranceAgreesWithTightToleranceTo1e6) {
  for (IntegratorKind k : {IntegratorOptions{}.kind, IntegratorKind::kDopri5}) {
    for (const auto& name : test::continuous_builtins()) {
      Scenario sc = test::builtin(name);
      sc.integrator.kind = k;
      const SimResult a = simulate(sc, {false});
      sc.integrator.rtol = sc.integrator.atol = 1e-10;
      const SimResult b = simulate(sc, {false});
      for (std::size_t i = 0; i < kStateSize; ++i)
        EXPECT_NEAR(a.summary.final_state[i], b.summary.final_state[i], agreement_bound(name))
            << to_string(k) << " " << name << " " << state_name(i);
    }
  }
}

// the two adaptive methods at the default tolerance: final states and the grid statistics
TEST(Simulator, Dop853AndDopri5AgreeOnEveryScenario) {
  for (const auto& name : test::continuous_builtins()) {
    Scenario sc = test::builtin(name);
    // auto does not use dop853 on a speed-profiled reference; see AutoPicksTheMethodByReference
    if (sc.build_reference().has_speed_profile()) continue;
    sc.integrator.kind = IntegratorKind::kDop853;
    const Summary a = simulate(sc, {false}).summary;
    sc.integrator.kind = IntegratorKind::kDopri5;
    const Summary b = simulate(sc, {false}).summary;
    for (std::size_t i = 0; i < kStateSize; ++i)
      EXPECT_NEAR(a.final_state[i], b.final_state[i], 1e-6) << name << " " << state_name(i);
    EXPECT_NEAR(a.rms_error.x_e, b.rms_error.x_e, 1e-6) << name;
    EXPECT_NEAR(a.rms_error.theta_e, b.rms_error.theta_e, 1e-6) << name;
    EXPECT_NEAR(a.peak_abs_tau_bar(0), b.peak_abs_tau_bar(0), 1e-6 * (1 + b.peak_abs_tau_bar(0))) << name;
    EXPECT_NEAR(a.peak_abs_tau_bar(1), b.peak_abs_tau_bar(1), 1e-6 * (1 + b.peak_abs_tau_bar(1))) << name;
    // dop853 needs far fewer evaluations at this accuracy
    EXPECT_LT(a.integrator.rhs_evals, 0.6 * static_cast<double>(b.integrator.rhs_evals)) << name;
  }
}

// auto: dopri5 on a path timed by a speed profile (where dop853 misses its tolerance: the first
// check shows it on waypoints_loop), dop853 otherwise and for the sampled-data plant
TEST(Simulator, AutoPicksTheMethodByReference) {
  Scenario wp = test::builtin("waypoints_loop");
  ASSERT_EQ(wp.integrator.kind, IntegratorKind::kAuto);
  ASSERT_TRUE(wp.build_reference().has_speed_profile());
  const State tight = [&] {
    Scenario t = wp;
    t.integrator.kind = IntegratorKind::kDopri5;
    t.integrator.rtol = t.integrator.atol = 1e-12;
    return simulate(t, {false}).summary.final_state;
  }();
  Scenario d8 = wp;
  d8.integrator.kind = IntegratorKind::kDop853;
  const Summary s8 = simulate(d8, {false}).summary;
  EXPECT_GT(std::abs(s8.final_state[5] - tight[5]), 1e-6);  // why auto does not pick dop853 here
  const Summary sa = simulate(wp, {false}).summary;
  EXPECT_EQ(sa.integrator.name, "dopri5");
  for (std::size_t i = 0; i < kStateSize; ++i)
    EXPECT_NEAR(sa.final_state[i], tight[i], 1e-6) << state_name(i);

  for (const char* name : {"line", "garage", "parallel", "circle", "regulation", "figure_eight"}) {
    Scenario sc = test::builtin(name);
    EXPECT_FALSE(sc.build_reference().has_speed_profile()) << name;
    EXPECT_EQ(simulate(sc, {false}).summary.integrator.name, "dop853") << name;
  }
  wp.control.rate_hz = 100.0;  // sampled-data: the plant's ODE does not contain the reference
  wp.duration_s = 2.0;
  wp.control.plant_integrator = PlantIntegrator::kIntegrator;  // (auto: Gauss-Legendre held periods)
  EXPECT_EQ(simulate(wp, {false}).summary.integrator.name, "dop853");
}

// the peaks are refined on the dense output: a 10 ms grid finds the peaks that a 0.1 ms grid
// sees, whatever the method's step sizes
TEST(Simulator, PeaksDoNotDependOnTheStepsOrTheGrid) {
  for (const auto& name : test::continuous_builtins()) {
    for (IntegratorKind k : {IntegratorKind::kDop853, IntegratorKind::kDopri5}) {
      Scenario sc = test::builtin(name);
      sc.integrator.kind = k;
      const Summary coarse = simulate(sc, {false}).summary;
      sc.output_dt_s = 1e-4;
      const Summary fine = simulate(sc, {false}).summary;
      const double got[4] = {coarse.peak_abs_tau_bar(0), coarse.peak_abs_tau_bar(1),
                             coarse.peak_abs_wheel_torque.right_n_m, coarse.peak_abs_wheel_torque.left_n_m};
      const double want[4] = {fine.peak_abs_tau_bar(0), fine.peak_abs_tau_bar(1),
                              fine.peak_abs_wheel_torque.right_n_m, fine.peak_abs_wheel_torque.left_n_m};
      for (int i = 0; i < 4; ++i)
        EXPECT_NEAR(got[i], want[i], 1e-6 * want[i]) << name << " " << to_string(k) << " peak " << i;
    }
  }
}

TEST(Simulator, NoStepCrossesABreakpoint) {
  // garage: v_r jumps at 5, 10, 14 s; the trace row at a breakpoint uses the later piece
  const SimResult r = simulate(test::builtin("garage"));
  for (const TraceRow& row : r.trace) {
    if (std::abs(row.t - 5.0) < 1e-9) {
      EXPECT_DOUBLE_EQ(row.ref.v, 0.0);
      EXPECT_DOUBLE_EQ(row.ref.w, kPi / 10);
    }
    if (std::abs(row.t - 4.99) < 1e-9) {
      EXPECT_DOUBLE_EQ(row.ref.v, 3.0);
    }
  }
}

TEST(Simulator, KinematicLineTrackingConverges) {
  Scenario sc = test::builtin("line");
  sc.plant_mode = PlantMode::kKinematic;
  for (double vd : {0.0, 0.5}) {
    sc.kinematic_disturbance.amplitude_v_m_per_s = vd;
    sc.kinematic_disturbance.amplitude_w_rad_per_s = -vd;
    const SimResult r = simulate(sc);
    ASSERT_EQ(r.summary.status, Status::kOk);
    EXPECT_LT(std::abs(r.summary.final_error.x_e), 1e-4);
    EXPECT_LT(std::abs(r.summary.final_error.y_e), 1e-4);
    EXPECT_LT(std::abs(r.summary.final_error.theta_e), 1e-4);
    EXPECT_GT(r.summary.rms_error.x_e, 1e-2);  // it did start away from the line
    // kinematic mode: velocities are the command plus v_d, no torques
    const TraceRow& row = r.trace[100];
    EXPECT_NEAR(row.x2.v, row.cmd.v + vd * std::exp(-row.t), 1e-12);
    EXPECT_EQ(r.summary.peak_abs_tau_bar, Vec2::Zero());
  }
}

TEST(Simulator, ReportsNonFiniteStateWithTimeAndQuantity) {
  Scenario sc = test::builtin("line");
  sc.integrator.kind = IntegratorKind::kRk4;
  sc.integrator.step_s = 0.1;  // unstable for kp / M = 1000 1/s
  sc.torque_controller.kp = Vec2(1e4, 1e4).asDiagonal();
  const SimResult r = simulate(sc);
  EXPECT_EQ(r.summary.status, Status::kDiverged);
  std::smatch m;
  ASSERT_TRUE(std::regex_match(r.summary.message, m,
                               std::regex(R"(non-finite (\S+) at t = ([0-9.e+-]+) s)")))
      << r.summary.message;
  const double t = std::stod(m[2].str());
  EXPECT_GT(t, 0.0);
  EXPECT_LT(t, 30.0);
  EXPECT_DOUBLE_EQ(r.summary.t_end, t);
  // the trace stops before the failure and holds only finite values
  ASSERT_FALSE(r.trace.empty());
  EXPECT_LT(r.trace.back().t, t);
  EXPECT_TRUE(std::isfinite(r.trace.back().tau_bar(0)));
}

TEST(Simulator, StepBudgetIsReported) {
  Scenario sc = test::builtin("circle");
  sc.integrator.max_steps = 10;
  const SimResult r = simulate(sc, {false});
  EXPECT_EQ(r.summary.status, Status::kStepLimit);
  EXPECT_NE(r.summary.message.find("max_steps"), std::string::npos) << r.summary.message;
}

// the torque jump just after a breakpoint off the output grid must reach the peak: robot at
// rest on a reference whose speed jumps 0 -> 10 m/s at 1.005 s, tau_bar_1 = -K_p e = 1e4 N there
TEST(Simulator, PeakIncludesTheTorqueJustAfterAnOffGridBreakpoint) {
  Scenario sc = test::builtin("line");
  sc.reference.kind = ReferenceKind::kPiecewise;
  sc.reference.pieces = {{LinePrimitive{0, 0, 0, 0}, 1.005}, {LinePrimitive{0, 0, 0, 10}, 0.0}};
  sc.initial_state = {0, 0, 0, 0, 0};
  sc.torque_controller.adaptive = false;
  sc.torque_controller.kp = Vec2(1000.0, 8.0).asDiagonal();
  sc.disturbance.enabled = false;
  sc.duration_s = 3.0;
  const SimResult r = simulate(sc);
  ASSERT_EQ(r.summary.status, Status::kOk);
  EXPECT_NEAR(r.summary.peak_abs_tau_bar(0), 1e4, 1e-6);
  double grid_peak = 0;
  for (const TraceRow& row : r.trace) grid_peak = std::max(grid_peak, std::abs(row.tau_bar(0)));
  EXPECT_LT(grid_peak, 0.99e4);  // the grid alone misses it
}

TEST(Simulator, RejectsRunsTooLargeToRecord) {
  Scenario sc = test::builtin("circle");
  sc.duration_s = 1e12;
  try {
    simulate(sc);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "output_dt_s: 0.01: gives 1e+14 output points over duration_s = 1e+12 s; at most "
                 "1e6 are allowed (output_dt_s >= 1e+06 s for this duration)");
  }
  // the property test's case: 1e6 s at the default 10 ms would be 1e8 rows (2.7 GB of
  // reference.csv, or bad_alloc under a 1 GB limit); exactly 1e6 points are accepted
  sc.duration_s = 1e6;
  try {
    sc.validate();
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "output_dt_s: 0.01: gives 1e+08 output points over duration_s = 1e+06 s; at most "
                 "1e6 are allowed (output_dt_s >= 1 s for this duration)");
  }
  sc.output_dt_s = 1.0;
  EXPECT_NO_THROW(sc.validate());
}

TEST(Simulator, SummaryStatisticsMatchTheTrace) {
  const SimResult r = simulate(test::builtin("circle"));
  double sq = 0, last5 = 0;
  for (const TraceRow& row : r.trace) {
    sq += row.error.y_e * row.error.y_e;
    if (row.t >= 25.0 - 1e-9) last5 = std::max(last5, std::abs(row.error.y_e));
  }
  EXPECT_NEAR(r.summary.rms_error.y_e, std::sqrt(sq / static_cast<double>(r.trace.size())), 1e-12);
  EXPECT_DOUBLE_EQ(r.summary.max_abs_error_last_5s.y_e, last5);
  EXPECT_DOUBLE_EQ(r.summary.final_error.y_e, r.trace.back().error.y_e);
}

// A run reads what an earlier run on the same reference and grid recorded at the grid times
// (src/sim/grid_reference.hpp): its trace and summary are the first run's, bit for bit (runs
// with other robots on one grid, as in a sweep, are compared with an older build by
// scripts/compare_builds.sh)
TEST(Simulator, GridValuesRecordedByAnEarlierRunGiveTheSameBits) {
  const auto text = [](const SimResult& r) {
    return std::regex_replace(summary_json(r.summary), std::regex("\"wall_time_s\": [^,\n]*"), "") +
           trace_csv(r.trace, r.summary.num_params);
  };
  for (const char* name : {"parallel", "park_parallel", "circle", "line"}) {
    Scenario sc = test::builtin(name);
    sc.output_dt_s = 0.0125;  // a grid no other test runs on: the first run records it
    const SimResult first = simulate(sc, {true});
    const SimResult second = simulate(sc, {true});
    ASSERT_EQ(first.trace.size(), second.trace.size()) << name;
    EXPECT_EQ(text(first), text(second)) << name;
  }
}
