// control.plant_integrator auto (issue 32): the ideal plant's held period by one 4-stage
// Gauss-Legendre step (src/sim/sampled_plants.hpp, HeldGaussLegendre), against closed forms and
// against dop853 at 1e-12.
#include <gtest/gtest.h>

#include <array>
#include <complex>
#include <cmath>

#include "../src/sim/sampled_plants.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;
using detail::HeldGaussLegendre;

namespace {
// v' = g_v - alpha v, w' = g_w - beta w with g constant; w starts at its rest value g_w / beta,
// so theta = theta0 + w0 t and, with v_inf = g_v / alpha,
//   v(t) = v_inf + (v0 - v_inf) e^{-alpha t},
//   x(t) + i y(t) = x0 + i y0 + e^{i theta0} [v_inf (e^{i w0 t} - 1) / (i w0)
//                   + (v0 - v_inf) (e^{(i w0 - alpha) t} - 1) / (i w0 - alpha)].
std::array<double, 5> constant_turn(const std::array<double, 5>& s0, double gv, double alpha,
                                    double t_s) {
  using C = std::complex<double>;
  const double w0 = s0[4], v_inf = gv / alpha;
  const C iw(0.0, w0);
  const C z = std::exp(C(0.0, s0[2])) *
              (v_inf * (std::exp(iw * t_s) - 1.0) / iw +
               (s0[3] - v_inf) * (std::exp((iw - alpha) * t_s) - 1.0) / (iw - alpha));
  return {s0[0] + z.real(), s0[1] + z.imag(), s0[2] + w0 * t_s,
          v_inf + (s0[3] - v_inf) * std::exp(-alpha * t_s), w0};
}

double max_gap(const std::array<double, 5>& a, const std::array<double, 5>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < 5; ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// n steps of h from s0 with the forcing constant
std::array<double, 5> held_steps(std::array<double, 5> s, double gv, double gw, double alpha,
                                 double beta, double h, int n) {
  HeldGaussLegendre gl;
  gl.prepare(h, 0.0, alpha, beta);
  for (int k = 0; k < n; ++k)
    gl.step(s, Eigen::Vector4d::Constant(gv), Eigen::Vector4d::Constant(gw), alpha, beta);
  return s;
}
}  // namespace

TEST(HeldPeriod, GaussLegendreStepMatchesTheClosedFormOfAConstantTurn) {
  const double alpha = 0.7, beta = 0.4, w0 = 0.9, gv = 2.1;
  const std::array<double, 5> s0 = {0.3, -1.2, 0.5, 0.25, w0};
  // one 1 ms period, and 100 periods of 10 ms
  const auto want1 = constant_turn(s0, gv, alpha, 1e-3);
  EXPECT_LE(max_gap(held_steps(s0, gv, beta * w0, alpha, beta, 1e-3, 1), want1), 1e-15);
  const auto want2 = constant_turn(s0, gv, alpha, 1.0);
  EXPECT_LE(max_gap(held_steps(s0, gv, beta * w0, alpha, beta, 1e-2, 100), want2), 1e-14);
}

TEST(HeldPeriod, GaussLegendreStepIsOfOrderEight) {
  // a coarse step, so that the truncation error shows above rounding: halving h divides the
  // local error by 2^9 for order 8
  const double alpha = 2.0, beta = 0.5, w0 = 4.0, gv = 3.0;
  const std::array<double, 5> s0 = {0.0, 0.0, 0.2, 1.0, w0};
  auto err = [&](double h) {
    return max_gap(held_steps(s0, gv, beta * w0, alpha, beta, h, 1), constant_turn(s0, gv, alpha, h));
  };
  const double e1 = err(0.2), e2 = err(0.1);
  EXPECT_GT(e2, 1e-14);  // above rounding
  // order 6 would give 128, order 10 2048
  EXPECT_GT(e1 / e2, 256.0) << e1 << " " << e2;
  EXPECT_LT(e1 / e2, 1024.0) << e1 << " " << e2;
}

TEST(HeldPeriod, GaussLegendreStepMatchesTheClosedFormOfVelocityAndHeading) {
  // w not at rest: w(t) = w_inf + (w0 - w_inf) e^{-beta t},
  // theta(t) = theta0 + w_inf t + (w0 - w_inf) (1 - e^{-beta t}) / beta; v as above
  const double alpha = 1.5, beta = 3.0, gv = -0.8, gw = 2.4;
  const std::array<double, 5> s0 = {0.0, 0.0, -0.4, 0.6, -1.1};
  const double t = 0.5, w_inf = gw / beta, v_inf = gv / alpha;
  const auto s = held_steps(s0, gv, gw, alpha, beta, 1e-3, 500);
  EXPECT_NEAR(s[3], v_inf + (s0[3] - v_inf) * std::exp(-alpha * t), 1e-14);
  EXPECT_NEAR(s[4], w_inf + (s0[4] - w_inf) * std::exp(-beta * t), 1e-14);
  EXPECT_NEAR(s[2], s0[2] + w_inf * t + (s0[4] - w_inf) * -std::expm1(-beta * t) / beta, 1e-14);
}

// the closed loop: 1 h of circle at 100 Hz (output every 1 s), auto at the default tolerance
// against every period by dop853 at rtol = atol = 1e-12
TEST(HeldPeriod, AnHourOfCircleAgreesWithDop853AtTightTolerance) {
#ifdef NHTRACK_SANITIZED_BUILD
  GTEST_SKIP() << "hour-long runs in Release only";
#endif
  Scenario sc = test::builtin("circle");
  sc.control.rate_hz = 100.0;
  sc.duration_s = 3600.0;
  sc.output_dt_s = 1.0;
  const SimResult fast_run = simulate(sc);
  const Summary& fast = fast_run.summary;
  Scenario ref = sc;
  ref.control.plant_integrator = PlantIntegrator::kIntegrator;
  ref.integrator.kind = IntegratorKind::kDop853;
  ref.integrator.rtol = ref.integrator.atol = 1e-12;
  const SimResult tight_run = simulate(ref);
  const Summary& tight = tight_run.summary;
  // at every output-grid point (1 s): the position, and each estimate against its largest
  // magnitude over the run (tau_m_hat_0 and _1 oscillate through 0)
  ASSERT_EQ(fast_run.trace.size(), tight_run.trace.size());
  Vec4 scale_th = Vec4::Zero(), scale_tm = Vec4::Zero();
  for (const TraceRow& r : tight_run.trace) {
    scale_th = scale_th.cwiseMax(r.theta_hat.cwiseAbs());
    scale_tm = scale_tm.cwiseMax(r.tau_m_hat.cwiseAbs());
  }
  double worst_pos = 0.0, worst_est = 0.0;
  for (std::size_t k = 0; k < tight_run.trace.size(); ++k) {
    const TraceRow &a = fast_run.trace[k], &b = tight_run.trace[k];
    worst_pos = std::max(worst_pos, std::hypot(a.pose.x - b.pose.x, a.pose.y - b.pose.y));
    for (int i = 0; i < 4; ++i) {
      if (scale_th(i) > 0.0)
        worst_est = std::max(worst_est, std::abs(a.theta_hat(i) - b.theta_hat(i)) / scale_th(i));
      if (scale_tm(i) > 0.0)
        worst_est = std::max(worst_est, std::abs(a.tau_m_hat(i) - b.tau_m_hat(i)) / scale_tm(i));
    }
  }
  EXPECT_LE(worst_pos, 1e-9);
  EXPECT_LE(worst_est, 1e-9);
  ASSERT_EQ(fast.status, Status::kOk);
  ASSERT_EQ(tight.status, Status::kOk);
  EXPECT_EQ(fast.integrator.name, "gauss_legendre4_held");
  EXPECT_EQ(fast.integrator.rhs_evals, 4 * 360000L);
  EXPECT_EQ(tight.integrator.name, "dop853");
  const double pos = std::hypot(fast.final_state[0] - tight.final_state[0],
                                fast.final_state[1] - tight.final_state[1]);
  EXPECT_LE(pos, 1e-9);
  EXPECT_LE(std::abs(fast.final_state[2] - tight.final_state[2]), 1e-9);
  for (std::size_t i = 5; i < kStateSize; ++i)
    EXPECT_LE(std::abs(fast.final_state[i] - tight.final_state[i]),
              1e-9 * std::abs(tight.final_state[i]))
        << state_name(i);
  // the run moved: the two did not agree by both staying put
  EXPECT_GT(std::hypot(tight.final_state[0], tight.final_state[1]), 1.0);
}

TEST(HeldPeriod, FallsBackToTheIntegratorWhereTheEstimateFails) {
  Scenario sc = test::builtin("circle");
  sc.control.rate_hz = 10.0;
  sc.duration_s = 2.0;
  // a disturbance at 60 rad/s: 6 rad per 0.1 s period
  sc.disturbance.frequency_rad_per_s = 60.0;
  const Summary s = simulate(sc, {false}).summary;
  ASSERT_EQ(s.status, Status::kOk);
  EXPECT_EQ(s.integrator.name, "dop853");
  // rk4 keeps its fixed step, and plant_integrator: integrator keeps dop853 everywhere
  sc.disturbance.frequency_rad_per_s = 3.0;
  EXPECT_EQ(simulate(sc, {false}).summary.integrator.name, "gauss_legendre4_held");
  Scenario r = sc;
  r.integrator.kind = IntegratorKind::kRk4;
  EXPECT_EQ(simulate(r, {false}).summary.integrator.name, "rk4");
  r = sc;
  r.control.plant_integrator = PlantIntegrator::kIntegrator;
  EXPECT_EQ(simulate(r, {false}).summary.integrator.name, "dop853");
}

TEST(HeldPeriod, PlantIntegratorKeyIsReadShownAndChecked) {
  const std::string base =
      "name: t\nduration_s: 1\nreference: {type: circle}\n"
      "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n";
  EXPECT_EQ(load_scenario_text(base, "s.yaml").control.plant_integrator, PlantIntegrator::kAuto);
  const Scenario s =
      load_scenario_text(base + "control: {rate_hz: 100, plant_integrator: integrator}\n", "s.yaml");
  EXPECT_EQ(s.control.plant_integrator, PlantIntegrator::kIntegrator);
  // `show` prints it, and its output reads back to the same value
  const std::string shown = scenario_to_yaml(s);
  EXPECT_NE(shown.find("plant_integrator: integrator"), std::string::npos) << shown;
  EXPECT_EQ(load_scenario_text(shown, "shown.yaml").control.plant_integrator,
            PlantIntegrator::kIntegrator);
  EXPECT_EQ(test::invalid_input_of([&] {
              load_scenario_text(base + "control: {plant_integrator: dop8}\n", "s.yaml");
            }),
            "s.yaml:5:29: control.plant_integrator: dop8: must be one of auto, integrator");
}
