// The estimators of torque_controller.estimator (include/nhtrack/control/estimator.hpp,
// docs/derivation.md section 19): least squares against the batch solution, the bounded gain,
// composite's Lyapunov-like derivative, the filters against closed forms, and learning the mass
// and inertia of a robot the project was not tuned for.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/control/estimator.hpp"
#include "nhtrack/controller.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

namespace nhtrack {
namespace {

ResolvedEstimator ls_params(double beta, double rho) {
  ResolvedEstimator r;
  r.type = EstimatorType::kLeastSquares;
  r.forgetting_rate_per_s = beta;
  r.max_gain_ratio = rho;
  r.p0_diagonal = Vec4(2.0, 0.5, 0.1, 0.02);
  r.weight = Vec2(1.0, 1.0 / (0.22 * 0.22));
  return r;
}

// Without forgetting, after n steps P^{-1} = P0^{-1} + sum h W^T N W and
// Theta_hat = P (P0^{-1} Theta_hat0 + sum h W^T N tau_f): the weighted least-squares solution.
TEST(LeastSquares, StepsEqualTheBatchSolution) {
  std::mt19937_64 gen(7);
  std::normal_distribution<double> n01;
  const ResolvedEstimator r = ls_params(0.0, 1.0);
  const Mat4 p0 = r.p0_diagonal.asDiagonal();
  Mat4 p = p0;
  Vec4 theta(20.0, 1.0, 0.0, 0.0);
  const Vec4 theta0 = theta;
  Mat4 info = p0.inverse();
  Vec4 rhs = info * theta0;
  const Vec4 truth(18.0, 0.9, 0.1, 0.02);
  for (int k = 0; k < 200; ++k) {
    const double h = 0.01 * (1.0 + 0.3 * std::sin(k));  // a jittering period
    Mat24 w;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 4; ++j) w(i, j) = n01(gen) * (j < 2 ? 0.5 : 5.0);
    const Vec2 tau = w * truth + Vec2(n01(gen), 0.2 * n01(gen));
    least_squares_step(r, 4, w, tau, h, p, theta);
    const Mat2 nn = r.weight.asDiagonal();
    info += h * w.transpose() * nn * w;
    rhs += h * w.transpose() * nn * tau;
  }
  const Mat4 p_batch = info.inverse();
  const Vec4 theta_batch = p_batch * rhs;
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(theta(i), theta_batch(i), 1e-9 * (1.0 + std::abs(theta_batch(i)))) << i;
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(p(i, j), p_batch(i, j), 1e-9 * p0(std::max(i, j), std::max(i, j))) << i << j;
  }
  // the estimate approaches the truth (noise of sd 1 N and 0.2 N m)
  EXPECT_NEAR(theta(0), 18.0, 0.5);
}

// Bounded-gain forgetting: with no excitation, P grows by exp(beta h) per step until
// tr(P P0^{-1}) = p rho, then stays; with rho = 1 it never exceeds P0.
TEST(LeastSquares, ForgettingIsBoundedByTheGainRatio) {
  const Mat24 w = Mat24::Zero();
  for (double rho : {1.0, 3.0}) {
    const ResolvedEstimator r = ls_params(0.1, rho);
    Mat4 p = r.p0_diagonal.asDiagonal();
    Vec4 theta(1.0, 2.0, 3.0, 4.0);
    double max_ratio = 0.0;
    for (int k = 0; k < 10000; ++k) {  // 100 s at 100 Hz: exp(10) unbounded
      least_squares_step(r, 4, w, Vec2::Zero(), 0.01, p, theta);
      double ratio = 0.0;
      for (int i = 0; i < 4; ++i) ratio += p(i, i) / r.p0_diagonal(i);
      max_ratio = std::max(max_ratio, ratio);
    }
    EXPECT_LE(max_ratio, 4.0 * rho * (1.0 + 1e-12)) << rho;
    EXPECT_GE(max_ratio, 4.0 * rho * (1.0 - 1e-12)) << rho;  // reached: forgetting was on
    EXPECT_EQ(theta, Vec4(1.0, 2.0, 3.0, 4.0)) << "no data, no motion";
  }
}

// Composite: with M e_dot = Y Theta_tilde - K_p e (no load, no internal model) and a filtered
// model that holds exactly (eps = W Theta_tilde), V = e^T Mbar e / 2 + Theta_tilde^T Gamma
// Theta_tilde / 2 has dV/dt = -e^T K_p e - eps^T K eps (K = diag(kappa_v, kappa_w)).
TEST(Composite, LyapunovDerivativeIsMinusTrackingAndPredictionError) {
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (bool friction : {false, true}) {
    AdaptiveTorqueParams tp;
    tp.kp = (Mat2() << 30.0, 2.0, 2.0, 5.0).finished();
    tp.wheel_friction.enabled = friction;
    tp.gamma = Mat4::Identity();
    tp.gamma.topLeftCorner(2, 2) << 2.0, 0.3, 0.3, 0.5;
    if (friction) tp.gamma(2, 2) = 4.0, tp.gamma(3, 3) = 400.0;
    tp.estimator.type = EstimatorType::kComposite;
    tp.estimator.prediction_gain_s_per_kg = 0.02;
    tp.estimator.prediction_gain_yaw_s_per_kg_m2 = 0.3;
    tp = tp.with_geometry(0.08, 0.22);
    tp.theta_hat0 = Vec4(20, 1, 0, 0);
    const AdaptiveTorqueController c(tp);
    ResolvedEstimator est;
    resolve_estimator(tp, 100.0, 6.0, est);
    ASSERT_EQ(est.prediction_gain, Vec2(0.02, 0.3));
    const int np = tp.num_params();
    for (int trial = 0; trial < 50; ++trial) {
      const double m = 18.0, inertia = 0.9;
      Vec4 theta(m, inertia, 0.1 * (1 + u(gen)), 0.02 * (1 + u(gen)));
      Vec4 theta_hat = theta + Vec4(5 * u(gen), 0.3 * u(gen), 0.05 * u(gen), 0.01 * u(gen));
      if (!friction) theta(2) = theta(3) = theta_hat(2) = theta_hat(3) = 0.0;
      const Velocity x2{u(gen), u(gen)};
      VelocityCommand cmd;
      cmd.v = x2.v + 0.1 * u(gen);
      cmd.w = x2.w + 0.1 * u(gen);
      cmd.v_dot = u(gen);
      cmd.w_dot = u(gen);
      const Vec2 e(x2.v - cmd.v, x2.w - cmd.w);
      Mat24 w = Mat24::Zero();
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < np; ++j) w(i, j) = u(gen);
      const Vec4 tt = theta_hat - theta;
      const Vec2 tau_f = w * theta;  // the filtered model holds
      const Vec2 eps = w * theta_hat - tau_f;
      Vec4 rate, tau_rate;
      c.rates(c.regressor(x2, cmd), e, theta_hat, Vec4::Zero(), rate, tau_rate);
      rate += composite_rate(est, c.gamma_inv(), w, eps);
      const Mat24 y = c.regressor(x2, cmd);
      const Vec2 m_edot = y * tt - tp.kp * e;  // Mbar e_dot
      const double vdot = e.dot(m_edot) + tt.dot(tp.gamma * rate);
      const Vec2 eps_t = w * tt;
      const double expected = -e.dot(tp.kp * e) - (0.02 * eps_t(0) * eps_t(0) + 0.3 * eps_t(1) * eps_t(1));
      EXPECT_NEAR(vdot, expected, 1e-10 * (1.0 + std::abs(expected))) << friction << " " << trial;
      EXPECT_LE(vdot, 0.0);
    }
  }
}

// The filters of a ramp v(t) = a t (w = 0): x2_f(t) = a (t - T (1 - exp(-t/T))), so that the
// filtered acceleration (v - v_f)/T = a (1 - exp(-t/T)), exactly at every sample (the ramp is
// linear between samples), and a torque held at tau0 gives tau_f = tau0 (1 - exp(-t/T)).
TEST(EstimatorFilters, RampAndStepAgreeWithClosedForms) {
  const double a = 0.7, t_c = 0.2, tau0 = 3.0;
  EstimatorState s;
  s.torque_last = Vec2(tau0, -tau0);
  double t = 0.0;
  Velocity last{0.0, 0.0};
  for (int k = 0; k < 300; ++k) {
    const double h = 0.01 * (1.0 + 0.5 * std::cos(k));  // a jittering period
    t += h;
    const Velocity now{a * t, 0.0};
    advance_filters(s, last, Mat24::Zero(), now, Mat24::Zero(), h, t_c, std::exp(-h / t_c));
    last = now;
    const Mat24 w = filtered_regressor(s, now, t_c);
    ASSERT_NEAR(w(0, 0), a * (1.0 - std::exp(-t / t_c)), 1e-12) << t;
    ASSERT_NEAR(s.torque_filtered(0), tau0 * (1.0 - std::exp(-t / t_c)), 1e-12) << t;
  }
}

// An 18 kg, 0.9 kg m^2 robot on the field profile at 100 Hz, the estimates 30 % high, 10
// minutes of the figure eight (tests/data/learn_18kg.yaml). Measured (docs/robustness.md):
// least_squares 18.08 kg, 0.908 kg m^2; composite 20.15 kg, 0.929 kg m^2; gradient 21.64 kg,
// 0.942 kg m^2.
TEST(Estimators, LearnTheMassAndInertiaOfAnUnseenRobot) {
  auto run = [](const char* type) {
    Scenario sc = load_scenario_file(std::string(NHTRACK_SOURCE_DIR) + "/tests/data/learn_18kg.yaml");
    sc.output_dt_s = 10.0;
    sc.torque_controller.estimator.type = std::string(type) == "gradient"    ? EstimatorType::kGradient
                                          : std::string(type) == "composite" ? EstimatorType::kComposite
                                                                             : EstimatorType::kLeastSquares;
    sc.validate();
    const Summary s = simulate(sc, {false}).summary;
    EXPECT_EQ(s.status, Status::kOk) << s.message;
    return Vec2(s.final_theta_hat(0) / 18.0 - 1.0, s.final_theta_hat(1) / 0.9 - 1.0);
  };
  const Vec2 ls = run("least_squares"), comp = run("composite"), grad = run("gradient");
  EXPECT_LE(std::abs(ls(0)), 0.05) << "least squares M_hat";
  EXPECT_LE(std::abs(ls(1)), 0.10) << "least squares I_hat";
  // composite learns, more slowly (its default gain is sized at full-torque excitation)
  EXPECT_LT(std::abs(comp(0)), 0.6 * 0.3) << "composite M_hat";
  EXPECT_LE(std::abs(comp(1)), 0.10) << "composite I_hat";
  // both better than the paper's gradient on M
  EXPECT_LT(std::abs(ls(0)), std::abs(grad(0)));
  EXPECT_LT(std::abs(comp(0)), std::abs(grad(0)));
  std::printf("M_hat, I_hat relative error: least_squares %.4f %.4f, composite %.4f %.4f, gradient %.4f %.4f\n",
              ls(0), ls(1), comp(0), comp(1), grad(0), grad(1));
}

// Through the Controller: the state's file form carries the estimator's state, and P starts at P0.
TEST(Estimators, StateFileCarriesTheFiltersAndTheGain) {
  Scenario sc = load_scenario_file(std::string(NHTRACK_SOURCE_DIR) + "/tests/data/learn_18kg.yaml");
  sc.torque_controller.estimator.type = EstimatorType::kLeastSquares;
  sc.validate();
  Controller c(sc);
  ResolvedEstimator est;
  resolve_estimator(sc.torque_controller.with_geometry(0.08, 0.22), 100.0, 6.0, est);
  EXPECT_EQ(c.state().estimator.gain.diagonal(), est.p0_diagonal);
  ControllerOutput out;
  for (int k = 0; k < 50; ++k) {
    ControllerMeasurement m;
    m.t_s = 0.01 * k;
    m.velocity = Velocity{0.02 * k, 0.01 * k};
    ASSERT_EQ(c.update(m, out), Status::kOk);
  }
  const ControllerState s = c.state();
  EXPECT_NE(s.estimator.torque_filtered, Vec2::Zero());
  const ControllerState back = parse_controller_state(format_controller_state(s));
  EXPECT_EQ(back.estimator.velocity_filtered, s.estimator.velocity_filtered);
  EXPECT_EQ(back.estimator.torque_filtered, s.estimator.torque_filtered);
  EXPECT_EQ(back.estimator.friction_filtered, s.estimator.friction_filtered);
  EXPECT_EQ(back.estimator.torque_last, s.estimator.torque_last);
  EXPECT_EQ(back.estimator.gain, s.estimator.gain);
}

}  // namespace
}  // namespace nhtrack
