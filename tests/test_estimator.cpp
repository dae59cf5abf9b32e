// The estimators of torque_controller.estimator (include/nhtrack/control/estimator.hpp,
// docs/derivation.md section 19): least squares against the batch solution, the bounded gain,
// composite's Lyapunov-like derivative, the filters against closed forms, and learning the mass
// and inertia of a robot the project was not tuned for.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/control/estimator.hpp"
#include "nhtrack/controller.hpp"
#include "nhtrack/io/scenario_io.hpp"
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

// torque_lag_s: the command c through the lag T_a, then the filter T, with the internal model's
// m acting at once. Solved by hand (dz/dt = (c - z)/T_a, df/dt = (z + m - f)/T):
//   z(t) = c + (z0 - c) e^{-t/T_a},
//   f(t) = u + (f0 - u) e^{-t/T} + (z0 - c) T_a (e^{-t/T_a} - e^{-t/T}) / (T_a - T),  u = c + m,
// and at T_a = T the last term is (z0 - c) (t/T) e^{-t/T}. Over jittering periods, exactly at
// every sample (the command is held); a T_a within 1e-9 of T agrees with the T_a = T form
// to 1e-8 (no cancellation).
TEST(EstimatorFilters, LaggedTorqueAgreesWithTheCascadeClosedForm) {
  const double t_c = 0.2, c = 1.5, m = -0.4, z0 = -2.0, f0 = 0.7;
  for (const double t_a : {0.015, 0.5, 0.2, 0.2 * (1.0 + 1e-9)}) {
    EstimatorState s;
    s.command_last = Vec2(c, -c);
    s.torque_last = Vec2(c + m, -(c + m));
    s.torque_applied = Vec2(z0, -z0);
    s.torque_filtered = Vec2(f0, -f0);
    double t = 0.0;
    for (int k = 0; k < 200; ++k) {
      const double h = 0.01 * (1.0 + 0.5 * std::cos(k));
      t += h;
      advance_filters(s, Velocity{}, Mat24::Zero(), Velocity{}, Mat24::Zero(), h, t_c, std::exp(-h / t_c), t_a,
                      std::exp(-h / t_a));
      const double u = c + m;
      const double cross = std::abs(t_a - t_c) > 1e-6 ? t_a * (std::exp(-t / t_a) - std::exp(-t / t_c)) / (t_a - t_c)
                                                       : (t / t_c) * std::exp(-t / t_c);
      const double f = u + (f0 - u) * std::exp(-t / t_c) + (z0 - c) * cross;
      // the near case differs from the T_a = T form by about (T_a - T)/T (t/T) e^{-t/T} |z0 - c|
      const double tol = std::abs(t_a - t_c) > 1e-6 || t_a == t_c ? 1e-12 : 1e-8;
      ASSERT_NEAR(s.torque_applied(0), c + (z0 - c) * std::exp(-t / t_a), 1e-12) << t_a << " " << t;
      ASSERT_NEAR(s.torque_filtered(0), f, tol) << t_a << " " << t;
      ASSERT_NEAR(s.torque_filtered(1), -f, tol) << t_a << " " << t;
    }
  }
}

// The `auto` settings (derived_settings.hpp), each against its formula written out here:
// field_circle's robot (r = 0.1 m, R = 0.25 m, nominals 12 kg and 6 kg m^2, wheel friction).
TEST(DerivedSettings, GammaPutsEveryParameterAtTheAdaptationFrequency) {
  auto derive = [](double limit, double omega) {
    Scenario sc = load_scenario_file(std::string(NHTRACK_SOURCE_DIR) + "/scenarios/field_circle.yaml");
    sc.torque_controller.gamma_auto = true;
    sc.torque_controller.adaptation_frequency_rad_per_s = omega;
    sc.torque_controller.excitation_threshold_auto = true;
    sc.torque_controller.regressor_velocity_time_constant_auto = true;
    sc.actuator_limits.wheel_torque_n_m = limit;
    return sc.effective_torque_controller();
  };
  const double r = 0.1, rr = 0.25, m = 12.0, i = 6.0;
  // no torque limit: a0 = 10 m/s^2, alpha0 = 10 rad/s^2; omega_a = 3 rad/s by default
  const AdaptiveTorqueParams p = derive(std::numeric_limits<double>::infinity(), std::nan(""));
  const Vec4 s2(100.0, 100.0, 4.0 / (r * r), 4.0 / (r * r * r * r));
  const Vec4 mi(m, i, m, m);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(p.gamma(k, k), s2(k) / (9.0 * mi(k)), 1e-12 * p.gamma(k, k)) << k;
    // the linearised channel's natural frequency sqrt(s^2 / (Gamma m)) is omega_a
    EXPECT_NEAR(std::sqrt(s2(k) / (p.gamma(k, k) * mi(k))), 3.0, 1e-12) << k;
  }
  EXPECT_TRUE(p.gamma.isDiagonal(0.0));
  EXPECT_FALSE(p.gamma_auto);
  EXPECT_EQ(p.robust.excitation_threshold, Vec2(0.05, 0.05));  // 0.005 of 10
  EXPECT_EQ(p.robust.regressor_velocity_time_constant_s, 0.02);  // 1 kHz: max(2 ms, 20 ms)
  // a 4 N m limit, omega_a = 5 rad/s: a0 = 2 L / (r M), alpha0 = 2 L R / (r I)
  const AdaptiveTorqueParams q = derive(4.0, 5.0);
  const double a0 = 2.0 * 4.0 / (r * m), alpha0 = 2.0 * 4.0 * rr / (r * i);
  EXPECT_NEAR(q.gamma(0, 0), a0 * a0 / (25.0 * m), 1e-12);
  EXPECT_NEAR(q.gamma(1, 1), alpha0 * alpha0 / (25.0 * i), 1e-12);
  EXPECT_NEAR(q.gamma(2, 2), s2(2) / (25.0 * m), 1e-12);
  EXPECT_NEAR(q.robust.excitation_threshold(0), 0.005 * a0, 1e-15);
  EXPECT_NEAR(q.robust.excitation_threshold(1), 0.005 * alpha0, 1e-15);
}

TEST(DerivedSettings, RegressorFilterFollowsTheRateAndAutoReadsBack) {
  auto load = [](std::vector<std::string> sets) {
    std::vector<Override> o;
    for (const auto& kv : sets) o.push_back(parse_override(kv));
    return load_scenario_file(std::string(NHTRACK_SOURCE_DIR) + "/tests/data/learn_18kg.yaml", o);
  };
  const Scenario at50 = load({"torque_controller.robust.regressor_velocity_time_constant_s=auto", "control.rate_hz=50"});
  EXPECT_TRUE(at50.torque_controller.regressor_velocity_time_constant_auto);
  EXPECT_EQ(at50.effective_torque_controller().robust.regressor_velocity_time_constant_s, 0.04);  // 2 periods
  // a number in a later layer replaces auto
  const Scenario given = load({"torque_controller.gamma=auto", "torque_controller.gamma=[1, 1, 4, 400]"});
  EXPECT_FALSE(given.torque_controller.gamma_auto);
  EXPECT_EQ(given.effective_torque_controller().gamma.diagonal(), Vec4(1, 1, 4, 400));
  // show's output of an auto gamma carries the frequency; numbers given over it drop it too
  const Scenario over = load({"torque_controller.gamma=auto", "torque_controller.adaptation_frequency_rad_per_s=5",
                              "torque_controller.gamma=[1, 1, 4, 400]"});
  EXPECT_TRUE(std::isnan(over.torque_controller.adaptation_frequency_rad_per_s));
  // show writes auto (the derived value as a comment), and what it writes reads back the same
  const Scenario a = load({"torque_controller.gamma=auto", "torque_controller.robust.excitation_threshold=auto"});
  const std::string text = scenario_to_yaml(a);
  EXPECT_NE(text.find("gamma: auto  # derived: diagonal ["), std::string::npos) << text;
  EXPECT_NE(text.find("excitation_threshold: auto  # derived: ["), std::string::npos) << text;
  const Scenario b = load_scenario_text(text, "shown.yaml");
  EXPECT_EQ(b.effective_torque_controller().gamma, a.effective_torque_controller().gamma);
  EXPECT_EQ(b.effective_torque_controller().robust.excitation_threshold,
            a.effective_torque_controller().robust.excitation_threshold);
}

TEST(DerivedSettings, MessagesNameTheKeyAndWhatIsMissing) {
  auto err = [](const std::vector<std::string>& sets) {
    return test::invalid_input_of([&] {
      std::vector<Override> o;
      for (const auto& kv : sets) o.push_back(parse_override(kv));
      load_scenario_file(std::string(NHTRACK_SOURCE_DIR) + "/scenarios/circle.yaml", o);
    });
  };
  EXPECT_EQ(err({"torque_controller.gamma=auto", "torque_controller.theta_hat0=[0, 0]"}),
            "--set torque_controller.gamma=auto: torque_controller.gamma: auto: needs a scale for M and I: set "
            "torque_controller.nominal_mass_kg and nominal_yaw_inertia_kg_m2, or theta_hat0's M and I > 0");
  EXPECT_EQ(err({"torque_controller.robust.regressor_velocity_time_constant_s=auto"}),
            "--set torque_controller.robust.regressor_velocity_time_constant_s=auto: "
            "torque_controller.robust.regressor_velocity_time_constant_s: auto: needs the sampled-data loop: set "
            "control.rate_hz (10 to 10000 Hz)");
  EXPECT_EQ(err({"torque_controller.adaptation_frequency_rad_per_s=2"}),
            "--set torque_controller.adaptation_frequency_rad_per_s=2: torque_controller.adaptation_frequency_rad_per_s: "
            "2: sizes gamma: auto only (gamma is given)");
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

// The 3 kg robot of docs/robustness.md (r = 0.05 m, R = 0.1 m, 1 N m) on learn_18kg's field
// profile, whose 10 ms motor lag and 5 ms latency least squares does not see unless told:
// measured M_hat +12 % without torque_lag_s, +3.6 % with 0.015 s (gamma: auto in both).
TEST(Estimators, ModellingTheTorqueLagRemovesTheMassBias) {
  auto mass_error = [](double lag) {
    std::vector<Override> o;
    for (const char* kv : {"robot.mass_kg=3", "robot.yaw_inertia_kg_m2=0.04", "robot.wheel_radius_m=0.05",
                           "robot.half_track_m=0.1", "actuator_limits.wheel_torque_n_m=1",
                           "torque_controller.nominal_mass_kg=3.9", "torque_controller.nominal_yaw_inertia_kg_m2=0.052",
                           "torque_controller.theta_hat0=[3.9, 0.052, 0, 0]", "torque_controller.gamma=auto",
                           "torque_controller.estimator.type=least_squares", "output_dt_s=10"})
      o.push_back(parse_override(kv));
    Scenario sc = load_scenario_file(std::string(NHTRACK_SOURCE_DIR) + "/tests/data/learn_18kg.yaml", o);
    sc.torque_controller.estimator.torque_lag_s = lag;
    const Summary s = simulate(sc, {false}).summary;
    EXPECT_EQ(s.status, Status::kOk) << s.message;
    return s.final_theta_hat(0) / 3.0 - 1.0;
  };
  const double with_lag = mass_error(0.015), without = mass_error(0.0);
  EXPECT_LT(std::abs(with_lag), 0.05);
  EXPECT_GT(without, 0.08);  // the unmodelled lag makes M_hat high
  std::printf("M_hat relative error: with torque_lag_s 0.015 %.4f, without %.4f\n", with_lag, without);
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
  // the lag's states are written only when not zero, and read back
  ControllerState lagged = s;
  lagged.estimator.command_last = Vec2(0.25, -0.5);
  lagged.estimator.torque_applied = Vec2(0.125, -0.375);
  const std::string text = format_controller_state(lagged);
  EXPECT_NE(text.find("estimator_torque_applied: [0.125, -0.375]"), std::string::npos) << text;
  EXPECT_EQ(format_controller_state(s).find("estimator_torque_applied"), std::string::npos);
  const ControllerState lb = parse_controller_state(text);
  EXPECT_EQ(lb.estimator.command_last, lagged.estimator.command_last);
  EXPECT_EQ(lb.estimator.torque_applied, lagged.estimator.torque_applied);
}

}  // namespace
}  // namespace nhtrack
