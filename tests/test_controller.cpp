// nhtrack::Controller (issue 30): one object for the robot's loop and the simulator. Its loop on
// SampledPlant is simulate()'s, bit for bit; the estimator is exact over the measured period
// (closed forms of the hold map and the low-pass); saturation freezes adaptation; bad
// measurements are refused without touching the state; the state's file form round-trips.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "nhtrack/controller.hpp"
#include "nhtrack/sim/plant.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// a circle at 100 Hz, with the options a robot uses
Scenario sampled_circle() {
  Scenario sc = test::builtin("circle");
  sc.control.rate_hz = 100.0;
  sc.duration_s = 10.0;
  return sc;
}

// An own loop of Controller on SampledPlant; the final state (x, y, theta, v, w, theta_hat,
// tau_m_hat) of the truth and the estimates.
std::array<double, 13> own_loop(const Scenario& sc) {
  SampledPlant plant(sc);
  Controller ctl(sc, plant.torque_limit_n_m());
  ControllerOutput out;
  std::string err;
  while (true) {
    const Measurement& m = plant.measurement();
    EXPECT_EQ(ctl.update({plant.time_s(), m.pose, m.x2}, out), Status::kOk);
    if (plant.step_index() == plant.steps_total()) break;
    EXPECT_EQ(plant.step(out.wheels, err), Status::kOk) << err;
  }
  const Pose q = plant.true_pose();
  const Velocity v = plant.true_velocity();
  const Vec4 th = ctl.state().theta_hat, tm = ctl.state().tau_m_hat;
  return {q.x, q.y, q.theta, v.v, v.w, th(0), th(1), th(2), th(3), tm(0), tm(1), tm(2), tm(3)};
}

}  // namespace

// The robot's loop (Controller on SampledPlant, as a user writes it) gives simulate()'s final
// state to the last bit: with every sensing and actuator model of field_circle, and with the
// paper's defaults, exact hold and Euler.
TEST(Controller, OwnLoopOnTheSampledPlantIsSimulateBitForBit) {
  std::vector<Scenario> cases;
  Scenario field = test::builtin("field_circle");
  field.duration_s = 5.0;
  cases.push_back(field);
  for (EstimatorUpdate u : {EstimatorUpdate::kExactHold, EstimatorUpdate::kEuler}) {
    Scenario sc = sampled_circle();
    sc.control.estimator_update = u;
    sc.actuator_limits.wheel_torque_n_m = 2.0;  // saturates at the start: frozen adaptation
    sc.actuator.torque_resolution_n_m = 0.01;
    cases.push_back(sc);
  }
  for (const Scenario& sc : cases) {
    const SimResult r = simulate(sc);
    ASSERT_EQ(r.summary.status, Status::kOk) << sc.name;
    const TraceRow& l = r.trace.back();
    const std::array<double, 13> sim = {l.pose.x,        l.pose.y,        l.pose.theta,
                                        l.x2.v,          l.x2.w,          l.theta_hat(0),
                                        l.theta_hat(1),  l.theta_hat(2),  l.theta_hat(3),
                                        l.tau_m_hat(0),  l.tau_m_hat(1),  l.tau_m_hat(2),
                                        l.tau_m_hat(3)};
    const std::array<double, 13> own = own_loop(sc);
    for (std::size_t i = 0; i < 13; ++i)
      EXPECT_TRUE(same_bits(own[i], sim[i])) << sc.name << " entry " << i << ": " << own[i]
                                             << " against " << sim[i];
  }
}

// Two updates h apart (h not the nominal period: a jittered loop): the internal model advanced
// by the closed form of (20) with the error held, for E = [[0, w], [-w, 0]] and the constant
// state, tau(h) = Phi tau + Psi b with Phi a rotation by w h and Psi = int_0^h Phi(s) ds.
TEST(Controller, InternalModelIsExactOverTheMeasuredPeriod) {
  Scenario sc = sampled_circle();
  sc.control.estimator_update = EstimatorUpdate::kExactHold;
  sc.torque_controller.tau_m_hat0 = Vec4(0.3, -0.2, 0.5, 0.0);
  Controller ctl(sc);
  ControllerOutput out;
  const Pose q{0.1, -5.2, 0.05};
  ASSERT_EQ(ctl.update({0.0, q, {0.2, 0.1}}, out), Status::kOk);
  ASSERT_FALSE(out.saturated);
  const Vec4 tau0 = out.tau_m_hat;
  const Vec4 rate = out.torque.tau_m_hat_dot;  // E tau + P^-1 F^T e
  const double w = 3.0;                        // the paper's E
  const Vec4 b = rate - sc.torque_controller.e * tau0;  // P^-1 F^T e
  for (double h : {0.0123, 0.0077, 0.5}) {
    Controller c = ctl;
    ControllerOutput o2;
    ASSERT_EQ(c.update({h, q, {0.2, 0.1}}, o2), Status::kOk);
    const double cs = std::cos(w * h), sn = std::sin(w * h);
    // Phi = [[c, s], [-s, c]]; Psi = [[s, 1 - c], [c - 1, s]] / w; the constant state: h b
    const double e0 = cs * tau0(0) + sn * tau0(1) + (sn * b(0) + (1.0 - cs) * b(1)) / w;
    const double e1 = -sn * tau0(0) + cs * tau0(1) + ((cs - 1.0) * b(0) + sn * b(1)) / w;
    const double e2 = tau0(2) + h * b(2);
    EXPECT_NEAR(o2.tau_m_hat(0), e0, 1e-14) << h;
    EXPECT_NEAR(o2.tau_m_hat(1), e1, 1e-14) << h;
    EXPECT_NEAR(o2.tau_m_hat(2), e2, 1e-14) << h;
    EXPECT_EQ(o2.tau_m_hat(3), 0.0);
    // Theta_hat by its rate held over h
    const Vec4 th = out.theta_hat + h * out.torque.theta_hat_dot;
    EXPECT_NEAR(o2.theta_hat(0), th(0), 1e-15) << h;
    EXPECT_NEAR(o2.theta_hat(1), th(1), 1e-15) << h;
  }
}

// The regressor velocity's low-pass over a measured period h: a step input u (held) after x0
// gives x0 + (u - x0)(1 - exp(-h/T)), for jittered periods too.
TEST(Controller, RegressorLowPassIsExactOverTheMeasuredPeriod) {
  Scenario sc = sampled_circle();
  const double tc = 0.05;
  sc.torque_controller.robust.regressor_velocity_time_constant_s = tc;
  Controller ctl(sc);
  ControllerOutput out;
  const Pose q{0.0, -5.0, 0.0};
  ASSERT_EQ(ctl.update({0.0, q, {0.0, 0.0}}, out), Status::kOk);
  EXPECT_EQ(ctl.state().x2_filtered.v, 0.0);
  ASSERT_EQ(ctl.update({0.01, q, {1.0, -2.0}}, out), Status::kOk);
  EXPECT_EQ(ctl.state().x2_filtered.v, 0.0);  // the sample enters after it is used
  double x = 0.0, t = 0.01;
  for (double h : {0.013, 0.0081, 0.01}) {
    t += h;
    ASSERT_EQ(ctl.update({t, q, {1.0, -2.0}}, out), Status::kOk);
    x = x + (1.0 - x) * (1.0 - std::exp(-h / tc));
    EXPECT_NEAR(ctl.state().x2_filtered.v, x, 1e-15) << h;
    EXPECT_NEAR(ctl.state().x2_filtered.w, -2.0 * x, 2e-15) << h;
  }
}

// Behind the reference and slower than it: both wheels push forward (a wrong sign in (22) or
// in the error would reverse them); ahead of it, they brake.
TEST(Controller, WheelTorquesPushTowardTheReference) {
  Scenario sc = test::builtin("line");
  sc.control.rate_hz = 100.0;
  sc.disturbance.enabled = false;
  sc.torque_controller.theta_hat0 = Vec4(10.0, 5.0, 0.0, 0.0);
  Controller ctl(sc);
  ControllerOutput out;
  // the line x = y = 10 t / sqrt 2 at heading pi/4; the robot on it, 1 m behind, at rest
  const double c = std::sqrt(0.5);
  ASSERT_EQ(ctl.update({0.0, {-c, -c, kPi / 4}, {0.0, 0.0}}, out), Status::kOk);
  EXPECT_GT(out.wheels.right_n_m, 0.0);
  EXPECT_GT(out.wheels.left_n_m, 0.0);
  EXPECT_GT(out.believed_error.x_e, 0.0);
  Controller ahead(sc);
  ASSERT_EQ(ahead.update({0.0, {c, c, kPi / 4}, {20.0, 0.0}}, out), Status::kOk);
  EXPECT_LT(out.wheels.right_n_m, 0.0);
  EXPECT_LT(out.wheels.left_n_m, 0.0);
}

// At the limit: the command is clamped, and with freeze_adaptation_when_saturated the
// estimates do not move over the next period.
TEST(Controller, SaturationClampsAndFreezesAdaptation) {
  Scenario sc = sampled_circle();
  sc.actuator_limits.wheel_torque_n_m = 0.5;
  Controller ctl(sc);
  ControllerOutput out;
  ASSERT_EQ(ctl.update({0.0, {3.0, -5.0, 1.0}, {0.0, 0.0}}, out), Status::kOk);
  ASSERT_TRUE(out.saturated);
  EXPECT_LE(std::abs(out.wheels.right_n_m), 0.5);
  EXPECT_LE(std::abs(out.wheels.left_n_m), 0.5);
  EXPECT_TRUE(out.torque.theta_hat_dot.isZero());
  EXPECT_TRUE(out.torque.tau_m_hat_dot.isZero());
  const ControllerState before = ctl.state();
  ASSERT_EQ(ctl.update({0.01, {3.0, -5.0, 1.0}, {0.0, 0.0}}, out), Status::kOk);
  EXPECT_EQ(out.theta_hat, before.theta_hat);
  // tau_m_hat: frozen means dtau/dt = 0 held (not E tau held): it stays
  EXPECT_EQ(out.tau_m_hat, before.tau_m_hat);
  sc.actuator_limits.freeze_adaptation_when_saturated = false;
  Controller moving(sc);
  ASSERT_EQ(moving.update({0.0, {3.0, -5.0, 1.0}, {0.0, 0.0}}, out), Status::kOk);
  EXPECT_FALSE(out.torque.theta_hat_dot.isZero());
}

TEST(Controller, BadMeasurementsAreRefusedAndLeaveTheStateAsItWas) {
  Controller ctl(sampled_circle());
  ControllerOutput out;
  ASSERT_EQ(ctl.update({0.0, {0.0, -5.0, 0.0}, {0.0, 0.0}}, out), Status::kOk);
  const ControllerState s = ctl.state();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ControllerMeasurement bad[] = {{0.0, {0.0, -5.0, 0.0}, {0.0, 0.0}},   // time repeated
                                       {-1.0, {0.0, -5.0, 0.0}, {0.0, 0.0}},  // time going back
                                       {0.01, {nan, -5.0, 0.0}, {0.0, 0.0}},
                                       {0.01, {0.0, -5.0, 0.0}, {0.0, INFINITY}},
                                       {nan, {0.0, -5.0, 0.0}, {0.0, 0.0}}};
  for (const ControllerMeasurement& m : bad) {
    out.wheels = {1.0, 1.0};
    EXPECT_EQ(ctl.update(m, out), Status::kInvalidMeasurement);
    EXPECT_EQ(out.wheels.right_n_m, 0.0);
    EXPECT_EQ(out.wheels.left_n_m, 0.0);
    EXPECT_EQ(ctl.state().theta_hat, s.theta_hat);
    EXPECT_EQ(ctl.state().t_last_s, s.t_last_s);
  }
  EXPECT_EQ(ctl.update({0.01, {0.0, -5.0, 0.0}, {0.0, 0.0}}, out), Status::kOk);
  EXPECT_STREQ(to_string(Status::kInvalidMeasurement), "invalid_measurement");
}

TEST(Controller, AnInvalidScenarioIsInvalidInputNamingTheField) {
  Scenario sc = sampled_circle();
  sc.control.rate_hz = 0.0;
  EXPECT_EQ(test::invalid_input_of([&] { Controller c(sc); }),
            "control.rate_hz: 0: a Controller runs a sampled-data loop: set control.rate_hz (10 to "
            "10000 Hz)");
  // the wheel map's geometry, for parameters built in code
  ControllerParams p = controller_params(sampled_circle(), PaperVelocityController({4.0, 4.0, 1.0 / 3.0, 0.5, 0.0}));
  p.geometry.half_track_m = 0.0;
  EXPECT_EQ(test::invalid_input_of([&] { Controller c(p, ControllerState{}); }),
            "robot.half_track_m: 0: must be finite and > 0");
  sc = sampled_circle();
  sc.torque_controller.kp(0, 0) = -1.0;
  EXPECT_NE(test::invalid_input_of([&] { Controller c(sc); }).find("torque_controller.kp"),
            std::string::npos);
}

// A robot starts where its last run ended: the state's file form gives it back to the last bit.
TEST(Controller, StateFileRoundTripsBitForBit) {
  Scenario sc = test::builtin("field_circle");
  sc.duration_s = 2.0;
  SampledPlant plant(sc);
  Controller ctl(sc, plant.torque_limit_n_m());
  ControllerOutput out;
  std::string err;
  for (int k = 0; k < 150; ++k) {
    const Measurement& m = plant.measurement();
    ASSERT_EQ(ctl.update({plant.time_s(), m.pose, m.x2}, out), Status::kOk);
    ASSERT_EQ(plant.step(out.wheels, err), Status::kOk);
  }
  const ControllerState s = ctl.state();
  const ControllerState back = parse_controller_state(format_controller_state(s), "s.state");
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(same_bits(back.theta_hat(i), s.theta_hat(i)));
    EXPECT_TRUE(same_bits(back.tau_m_hat(i), s.tau_m_hat(i)));
    EXPECT_TRUE(same_bits(back.theta_hat_dot(i), s.theta_hat_dot(i)));
    EXPECT_TRUE(same_bits(back.tau_m_hat_dot(i), s.tau_m_hat_dot(i)));
  }
  EXPECT_TRUE(same_bits(back.x2_filtered.v, s.x2_filtered.v));
  EXPECT_TRUE(same_bits(back.t_last_s, s.t_last_s));
  EXPECT_EQ(back.started, s.started);
  // the same next command from the restored controller
  Controller restored(sc, plant.torque_limit_n_m());
  restored.set_state(back);
  ControllerOutput a, b;
  const Measurement& m = plant.measurement();
  ASSERT_EQ(ctl.update({plant.time_s(), m.pose, m.x2}, a), Status::kOk);
  ASSERT_EQ(restored.update({plant.time_s(), m.pose, m.x2}, b), Status::kOk);
  EXPECT_TRUE(same_bits(a.wheels.right_n_m, b.wheels.right_n_m));
  EXPECT_TRUE(same_bits(a.wheels.left_n_m, b.wheels.left_n_m));
}

TEST(Controller, StateFileErrorsAreLocated) {
  const std::string good = format_controller_state(ControllerState{});
  auto err = [](const std::string& text) {
    return test::invalid_input_of([&] { parse_controller_state(text, "s.state"); });
  };
  EXPECT_EQ(err("theta_hat: [1, 2, 3]\n"), "s.state:1:12: state.theta_hat: [1, 2, 3]: must be a list of 4 finite numbers");
  EXPECT_EQ(err("theta_hatt: [1, 2, 3, 4]\n"), "s.state:1:1: state.theta_hatt: theta_hatt: unknown key");
  EXPECT_EQ(err("t_last_s: nan\n"), "s.state:1:11: state.t_last_s: nan: must be a finite number");
  // 21 lines: the comment, 12 keys and the estimator's 7
  EXPECT_EQ(err(good + "started: true\n"), "s.state:21:1: state.started: started: duplicate key");
  // a state written before the estimator's keys is still read (its filters and gain zero)
  {
    std::string old_form;
    for (std::size_t pos = 0; pos < good.size();) {
      const std::size_t nl = good.find('\n', pos);
      const std::string line = good.substr(pos, nl - pos + 1);
      if (line.rfind("estimator_", 0) != 0) old_form += line;
      pos = nl + 1;
    }
    EXPECT_EQ(err(old_form), "(accepted)");
  }
  EXPECT_EQ(err("started: yes\n"), "s.state:1:10: state.started: yes: must be true or false");
  EXPECT_EQ(err("# nothing\n"), "s.state: state.theta_hat: (missing): is required");
  // entries beyond p must be 0, and so must their rates
  ControllerState s;
  s.theta_hat(3) = 1.0;
  Controller ctl(sampled_circle());
  EXPECT_EQ(test::invalid_input_of([&] { ctl.set_state(s); }),
            "state.theta_hat[3]: 1: must be 0: the controller has 2 parameters");
  s = ControllerState{};
  s.tau_m_hat_dot(3) = 0.5;
  EXPECT_EQ(test::invalid_input_of([&] { ctl.set_state(s); }),
            "state: (rates beyond p or q): the rates beyond the controller's 2 parameters and 3 "
            "internal-model states must be 0");
  // the controller's own state passes its own check after updates
  ControllerOutput out;
  ASSERT_EQ(ctl.update({0.0, {0.0, -5.0, 0.0}, {0.0, 0.0}}, out), Status::kOk);
  ASSERT_EQ(ctl.update({0.01, {0.0, -5.0, 0.0}, {0.1, 0.0}}, out), Status::kOk);
  EXPECT_TRUE(ctl.set_state(ctl.state()));
  EXPECT_TRUE(ctl.set_state(parse_controller_state(format_controller_state(ctl.state()))));
}

// The messages that the build without exceptions records (tests/controller_noexcept_test.cpp
// expects the same strings): the library with exceptions throws them.
TEST(Controller, ParameterChecksThrowTheMessagesTheNoExceptionBuildRecords) {
  AdaptiveTorqueParams tp;
  tp.kp(0, 0) = -1.0;
  EXPECT_EQ(test::invalid_input_of([&] { AdaptiveTorqueController c(tp); }),
            "torque_controller.kp: [[-1, 0], [0, 8]]: must be positive definite (smallest eigenvalue -1)");
  const AdaptiveTorqueParams good;
  EXPECT_EQ(test::invalid_input_of([&] {
              Controller c(ControllerParams{PaperVelocityController({4.0, 4.0, 1.0 / 3.0, 0.5, 0.0}),
                                            AdaptiveTorqueController(good), RobotParams{}, 20.0, true, 0.0,
                                            EstimatorUpdate::kExactHold, -5.0, 0.0},
                           ControllerState{});
            }),
            "control.rate_hz: -5: must be finite and > 0");
  EXPECT_EQ(test::invalid_input_of([&] { PaperVelocityController v({4.0, 4.0, 0.8, 0.5, 0.0}); }),
            "velocity_controller.epsilon: 0.8: epsilon * (1 + gamma) = 1.2000000000000002 must be < 8/9 "
            "so that alpha stays > 0");
  // and with exceptions an ErrorCapture sees nothing: the check threw past it
  ErrorCapture check;
  EXPECT_NE(test::invalid_input_of([&] { AdaptiveTorqueController c(tp); }), "(accepted)");
  EXPECT_FALSE(check.failed());
}
