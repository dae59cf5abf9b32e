// The centre-of-mass offset term (robot.com_offset_m in the plant, torque_controller.com_offset_m
// in the controller; docs/derivation.md section 13): the plant's rates against Newton-Euler on
// the centre of mass by finite differences, the Lyapunov identity with d != 0 (and that it
// fails without the term or with its sign flipped), the closed loop on a turning reference, the
// wire and the YAML round trips, and the checks of the new keys.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/control/wire.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/model/robot.hpp"
#include "nhtrack/sim/plant.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

using State5 = std::array<double, 5>;  // x, y, theta, v, w

State5 rate(const RobotParams& p, const State5& s, const Vec2& tau) {
  const Vec2 a = velocity_rate(p, {s[3], s[4]}, tau, Vec2::Zero());
  const Pose dq = pose_rate({s[0], s[1], s[2]}, {s[3], s[4]});
  return {dq.x, dq.y, dq.theta, a(0), a(1)};
}

// classic RK4 over t with constant tau
State5 integrate(const RobotParams& p, State5 s, const Vec2& tau, double t, int n) {
  const double h = t / n;
  auto axpy = [](const State5& a, double c, const State5& b) {
    State5 r;
    for (int i = 0; i < 5; ++i) r[i] = a[i] + c * b[i];
    return r;
  };
  for (int k = 0; k < n; ++k) {
    const State5 k1 = rate(p, s, tau), k2 = rate(p, axpy(s, h / 2, k1), tau);
    const State5 k3 = rate(p, axpy(s, h / 2, k2), tau), k4 = rate(p, axpy(s, h, k3), tau);
    for (int i = 0; i < 5; ++i) s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  return s;
}

}  // namespace

// The reduced model M dv/dt - M d w^2 = tau_1, I dw/dt + M d v w = tau_2 against the rigid body
// it came from: along a trajectory of velocity_rate, the centre of mass p_c = (x + d cos theta,
// y + d sin theta), differenced twice, must satisfy M a_c,x = tau_1 in the body frame (the
// wheels push along x at the axle), and the lateral wheel force F_y = M a_c,y must satisfy
// I_c d2theta/dt2 = tau_2 - d F_y about the centre of mass, I_c = I - M d^2.
TEST(ComOffset, PlantRatesAreNewtonEulerOnTheCentreOfMass) {
  test::Rng rng(29);
  for (int i = 0; i < 20; ++i) {
    RobotParams p;
    p.mass_kg = rng.uniform(5, 30);
    p.com_offset_m = rng.uniform(-0.3, 0.3);
    p.yaw_inertia_kg_m2 = p.mass_kg * p.com_offset_m * p.com_offset_m + rng.uniform(0.5, 8);
    const Vec2 tau(rng.uniform(-20, 20), rng.uniform(-5, 5));
    const State5 s0 = {rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-3, 3), rng.uniform(-1.5, 1.5),
                       rng.uniform(-2, 2)};
    const double t = 0.3, h = 1e-3;
    std::array<State5, 3> s;
    for (int j = 0; j < 3; ++j) s[j] = integrate(p, s0, tau, t + (j - 1) * h, 3000 + 10 * j);
    const double d = p.com_offset_m;
    std::array<Vec2, 3> c;
    for (int j = 0; j < 3; ++j) c[j] = Vec2(s[j][0] + d * std::cos(s[j][2]), s[j][1] + d * std::sin(s[j][2]));
    const Vec2 acc = (c[2] - 2 * c[1] + c[0]) / (h * h);
    const double th = s[1][2];
    const double ax = std::cos(th) * acc(0) + std::sin(th) * acc(1);
    const double ay = -std::sin(th) * acc(0) + std::cos(th) * acc(1);
    const double alpha = (s[2][2] - 2 * s[1][2] + s[0][2]) / (h * h);
    const double fy = p.mass_kg * ay;
    const double ic = p.yaw_inertia_kg_m2 - p.mass_kg * d * d;
    EXPECT_NEAR(p.mass_kg * ax, tau(0), 1e-4 * (1 + std::abs(tau(0)))) << "case " << i;
    EXPECT_NEAR(ic * alpha, tau(1) - d * fy, 1e-4 * (1 + std::abs(tau(1)) + std::abs(d * fy))) << "case " << i;
    // and the rates are not those of d = 0 (the check above would catch a dropped term)
    RobotParams p0 = p;
    p0.com_offset_m = 0.0;
    const Vec2 a = velocity_rate(p, {s[1][3], s[1][4]}, tau, Vec2::Zero());
    const Vec2 a0 = velocity_rate(p0, {s[1][3], s[1][4]}, tau, Vec2::Zero());
    if (std::abs(d * s[1][4]) > 0.01) {
      EXPECT_GT((a - a0).norm(), 1e-3);
    }
  }
}

// d = 0 is the arithmetic of the model without the term, to the last bit
TEST(ComOffset, ZeroOffsetRatesAreThoseWithoutTheTerm) {
  RobotParams p;
  p.friction_v_n_s_per_m = 0.3;
  p.friction_w_n_m_s = 0.7;
  const Vec2 a = velocity_rate(p, {0.7, -1.3}, Vec2(1.1, -0.4), Vec2(0.01, 0.2));
  EXPECT_EQ(a(0), (1.1 + 0.01 - 0.3 * 0.7) / p.mass_kg);
  EXPECT_EQ(a(1), (-0.4 + 0.2 - 0.7 * -1.3) / p.yaw_inertia_kg_m2);
}

namespace {

struct Case {
  RobotParams robot;
  AdaptiveTorqueParams params;
  Velocity x2;
  VelocityCommand cmd;
  Vec4 theta_hat, tau_m, tau_m_hat;
  Vec2 tau_l;
};

Case random_case(test::Rng& r) {
  Case c;
  c.robot.mass_kg = r.uniform(1, 30);
  c.robot.yaw_inertia_kg_m2 = r.uniform(0.5, 10);
  c.robot.com_offset_m = r.uniform(-0.4, 0.4);
  c.params.com_offset_m = c.robot.com_offset_m;
  c.params.kp = (Mat2() << r.uniform(1, 20), 0, 0, r.uniform(1, 20)).finished();
  c.params.gamma = Vec4(r.uniform(0.1, 3), r.uniform(0.1, 3), 1, 1).asDiagonal();
  const double pa = r.uniform(0.5, 3);
  c.params.p = Vec4(pa, pa, r.uniform(0.5, 3), 1.0).asDiagonal();
  c.x2 = {r.uniform(-3, 3), r.uniform(-2, 2)};
  c.cmd = {r.uniform(-3, 3), r.uniform(-2, 2), r.uniform(-5, 5), r.uniform(-5, 5)};
  c.theta_hat = Vec4(r.uniform(-20, 20), r.uniform(-20, 20), 0, 0);
  c.tau_m = Vec4(r.uniform(-10, 10), r.uniform(-10, 10), r.uniform(-10, 10), 0);
  c.tau_m_hat = Vec4(r.uniform(-10, 10), r.uniform(-10, 10), r.uniform(-10, 10), 0);
  c.tau_l = Vec2(r.uniform(-5, 5), r.uniform(-5, 5));
  return c;
}

// dV/dt from the closed-loop rates minus -e^T K_p e + e^T tau_l + 1/2 tau~^T (PE + E^T P) tau~
double lyapunov_residual(const Case& c, const TorqueOutput& out) {
  const Vec4 theta(c.robot.mass_kg, c.robot.yaw_inertia_kg_m2, 0, 0);
  const Mat2 mbar = Vec2(c.robot.mass_kg, c.robot.yaw_inertia_kg_m2).asDiagonal();
  const Vec2 e(c.x2.v - c.cmd.v, c.x2.w - c.cmd.w);
  const Vec2 x2_dot = velocity_rate(c.robot, c.x2, out.tau_bar, c.tau_l + c.params.f * c.tau_m);
  const Vec2 e_dot = x2_dot - Vec2(c.cmd.v_dot, c.cmd.w_dot);
  const Vec4 th_err = c.theta_hat - theta, tm_err = c.tau_m_hat - c.tau_m;
  const double v_dot = e.dot(mbar * e_dot) + th_err.dot(c.params.gamma * out.theta_hat_dot) +
                       tm_err.dot(c.params.p * (out.tau_m_hat_dot - c.params.e * c.tau_m));
  const Mat4 sym = c.params.p * c.params.e + c.params.e.transpose() * c.params.p;
  return v_dot - (-e.dot(c.params.kp * e) + e.dot(c.tau_l) + 0.5 * tm_err.dot(sym * tm_err));
}

}  // namespace

// With the plant's d and the controller's equal, the identity of section 6 holds exactly; with
// the term off (controller d = 0) or its sign flipped it does not
TEST(ComOffset, LyapunovIdentityHoldsWithTheTermAndFailsWithoutIt) {
  test::Rng rng(2907);
  int off_caught = 0, flip_caught = 0;
  const int n = 500;
  for (int i = 0; i < n; ++i) {
    Case c = random_case(rng);
    TorqueOutput out;
    AdaptiveTorqueController(c.params).compute(c.x2, c.cmd, c.theta_hat, c.tau_m_hat, out);
    EXPECT_NEAR(lyapunov_residual(c, out), 0.0, 1e-8) << "case " << i;
    for (double factor : {0.0, -1.0}) {
      AdaptiveTorqueParams q = c.params;
      q.com_offset_m = factor * c.params.com_offset_m;
      AdaptiveTorqueController(q).compute(c.x2, c.cmd, c.theta_hat, c.tau_m_hat, out);
      if (std::abs(lyapunov_residual(c, out)) > 1e-6) ++(factor == 0.0 ? off_caught : flip_caught);
    }
  }
  EXPECT_GE(off_caught, n * 9 / 10);
  EXPECT_GE(flip_caught, n * 9 / 10);
}

// The regressor's M column carries C(x2) x2* / M = d (-w w*, w v*), and d = 0 leaves Y as it was
TEST(ComOffset, RegressorMassColumnCarriesTheCoriolisTerms) {
  AdaptiveTorqueParams p;
  const VelocityCommand cmd{0.8, 0.5, 0.3, -0.2};
  const Velocity x2{0.7, 0.6};
  const Mat24 y0 = AdaptiveTorqueController(p).regressor(x2, cmd);
  p.com_offset_m = 0.2;
  const Mat24 y = AdaptiveTorqueController(p).regressor(x2, cmd);
  EXPECT_DOUBLE_EQ(y(0, 0), 0.3 - 0.2 * 0.6 * 0.5);
  EXPECT_DOUBLE_EQ(y(1, 0), 0.2 * 0.6 * 0.8);
  EXPECT_EQ(y(1, 1), y0(1, 1));
  EXPECT_EQ(y0(1, 0), 0.0);
  EXPECT_EQ(y0(0, 0), 0.3);
}

namespace {

// the circle of radius 1 m at 1 m/s (w = 1 rad/s), started on it, on an ideal robot of twice the
// shipped mass and inertia with its centre of mass 0.2 m ahead; computed torque with the exact
// M and I (not adaptive) and no disturbance, so that C(x2) is the only model error; the
// controller's d as given
Summary circle_run(double controller_d) {
  const std::vector<Override> ov = {
      {"robot.mass_kg", "20"},           {"robot.yaw_inertia_kg_m2", "10"},
      {"robot.com_offset_m", "0.2"},     {"reference.radius_m", "1"},
      {"reference.speed_m_per_s", "1"},  {"duration_s", "20"},
      {"disturbance.enabled", "false"},  {"initial_state.x_m", "0"},
      {"initial_state.y_m", "-1"},       {"initial_state.theta_rad", "0"},
      {"initial_state.v_m_per_s", "1"},  {"initial_state.w_rad_per_s", "1"},
      {"torque_controller.adaptive", "false"}, {"torque_controller.theta_hat0", "[20, 10]"},
      {"torque_controller.com_offset_m", std::to_string(controller_d)}};
  return simulate(load_scenario_file(test::scenario_path("circle"), ov), {false}).summary;
}

}  // namespace

// A wrong sign is caught in closed loop: with the term the robot stays on the circle (the model
// is then exact), without it it drifts off by decimetres, and with its sign flipped further
TEST(ComOffset, TermRemovesTheTrackingErrorOnATurningReference) {
  const Summary on = circle_run(0.2), off = circle_run(0.0), flipped = circle_run(-0.2);
  ASSERT_EQ(on.status, Status::kOk);
  ASSERT_EQ(off.status, Status::kOk);
  ASSERT_EQ(flipped.status, Status::kOk);
  auto pos = [](const Summary& s) { return std::hypot(s.rms_error.x_e, s.rms_error.y_e); };
  RecordProperty("rms_on_m", std::to_string(pos(on)));
  RecordProperty("rms_off_m", std::to_string(pos(off)));
  RecordProperty("rms_flipped_m", std::to_string(pos(flipped)));
  EXPECT_LT(pos(on), 1e-6) << pos(on);
  EXPECT_GT(pos(off), 0.1) << pos(off);
  EXPECT_GT(pos(flipped), 2.0 * pos(off)) << pos(off) << " " << pos(flipped);
}

// The ideal plant with d != 0 leaves the exact held-period step (its v, w equations are no
// longer linear and decoupled) and integrates; it agrees with the continuous loop's plant
TEST(ComOffset, SampledIdealPlantIntegratesTheTerm) {
  const std::vector<Override> ov = {{"robot.com_offset_m", "0.2"}, {"torque_controller.com_offset_m", "0.2"},
                                    {"control.rate_hz", "100"},    {"duration_s", "5"}};
  const Summary s = simulate(load_scenario_file(test::scenario_path("circle"), ov), {false}).summary;
  ASSERT_EQ(s.status, Status::kOk) << s.message;
  const std::vector<Override> ov0 = {{"control.rate_hz", "100"}, {"duration_s", "5"}};
  const Summary s0 = simulate(load_scenario_file(test::scenario_path("circle"), ov0), {false}).summary;
  EXPECT_NE(s.final_state[3], s0.final_state[3]);  // the term acts
  EXPECT_EQ(s0.integrator.name, "gauss_legendre4_held");
  EXPECT_EQ(s.integrator.name.find("gauss_legendre4_held"), std::string::npos) << s.integrator.name;
}

// torque_controller.com_offset_m crosses the wire: the rebuilt controller commands the same
// torques to the last bit
TEST(ComOffset, WireCarriesTheControllersOffset) {
  Scenario sc = load_scenario_file(test::scenario_path("park_slot"),
                                   std::vector<Override>{{"robot.com_offset_m", "0.2"},
                                                         {"torque_controller.com_offset_m", "0.2"},
                                                         {"control.rate_hz", "100"},
                                                         {"duration_s", "15"}});
  SampledPlant plant(sc);
  Controller ctl(sc, plant.torque_limit_n_m());
  std::vector<double> v(wire::kMaxParamValues);
  const int n = wire::encode_params(ctl.params(), ctl.state(), v.data());
  wire::ParamsSpec spec;
  const char* why = nullptr;
  ASSERT_TRUE(wire::decode_params(v.data(), n, spec, why)) << why;
  EXPECT_EQ(spec.torque.com_offset_m, 0.2);
  Controller copy(wire::make_controller_params(spec), wire::initial_state_of(spec));
  ControllerOutput a, b;
  std::string err;
  while (true) {
    const Measurement& m = plant.measurement();
    const ControllerMeasurement cm{plant.time_s(), m.pose, m.x2};
    ASSERT_EQ(ctl.update(cm, a), Status::kOk);
    ASSERT_EQ(copy.update(cm, a.ref, b), Status::kOk);
    ASSERT_EQ(std::memcmp(&a.wheels.right_n_m, &b.wheels.right_n_m, sizeof(real)), 0);
    ASSERT_EQ(std::memcmp(&a.wheels.left_n_m, &b.wheels.left_n_m, sizeof(real)), 0);
    if (plant.step_index() == plant.steps_total()) break;
    ASSERT_EQ(plant.step(a.wheels, err), Status::kOk) << err;
  }
}

// show writes both keys and reads them back
TEST(ComOffset, ShowRoundTripsBothKeys) {
  const Scenario sc = load_scenario_file(test::scenario_path("park_parallel"),
                                         std::vector<Override>{{"robot.com_offset_m", "0.15"},
                                                               {"torque_controller.com_offset_m", "-0.05"}});
  const std::string text = scenario_to_yaml(sc);
  EXPECT_NE(text.find("com_offset_m: 0.15"), std::string::npos);
  EXPECT_NE(text.find("com_offset_m: -0.05"), std::string::npos);
  const Scenario back = load_scenario_text(text, "shown.yaml");
  EXPECT_EQ(back.robot.com_offset_m, 0.15);
  EXPECT_EQ(back.torque_controller.com_offset_m, -0.05);
  EXPECT_EQ(scenario_to_yaml(back), text);
}

// The composite and least-squares estimators' prediction model carries the term too
// (measured_regressor: (-d w^2, d v w) in the mass column, filtered): the 18 kg robot of
// tests/data/learn_18kg.yaml with its centre of mass 0.2 m ahead, least squares for 10 min on
// the figure eight, learns M and I with the term; told d = 0 it learns them worse.
TEST(ComOffset, LeastSquaresLearnsWithTheTermInItsPredictionModel) {
#ifdef NHTRACK_SANITIZED_BUILD
  GTEST_SKIP() << "two 10-min runs with Coulomb time stepping: Release only";
#endif
  auto run = [](const char* d_ctl) {
    const std::vector<Override> o = {{"torque_controller.estimator.type", "least_squares"},
                                     {"robot.com_offset_m", "0.2"},
                                     {"torque_controller.com_offset_m", d_ctl},
                                     {"output_dt_s", "10"}};
    const Summary s =
        simulate(load_scenario_file(std::string(NHTRACK_SOURCE_DIR) + "/tests/data/learn_18kg.yaml", o), {false})
            .summary;
    EXPECT_EQ(s.status, Status::kOk) << s.message;
    return Vec2(s.final_theta_hat(0) / 18.0 - 1.0, s.final_theta_hat(1) / 0.9 - 1.0);
  };
  const Vec2 with = run("0.2"), without = run("0");
  std::printf("relative error of M_hat, I_hat: with the term %.4f %.4f, without %.4f %.4f\n", with(0), with(1),
              without(0), without(1));
  EXPECT_LE(std::abs(with(0)), 0.05);
  EXPECT_LE(std::abs(with(1)), 0.10);
  EXPECT_GT(std::abs(without(0)) + std::abs(without(1)), 2.0 * (std::abs(with(0)) + std::abs(with(1))));
}

TEST(ComOffset, NonFiniteOffsetsAreRefused) {
  auto message = [](std::vector<Override> ov) {
    try {
      load_scenario_file(test::scenario_path("park_parallel"), ov);
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(message({{"robot.com_offset_m", "inf"}}).find("robot.com_offset_m: inf: must be finite"),
            std::string::npos)
      << message({{"robot.com_offset_m", "inf"}});
  EXPECT_NE(message({{"torque_controller.com_offset_m", "nan"}})
                .find("torque_controller.com_offset_m: nan: must be finite"),
            std::string::npos)
      << message({{"torque_controller.com_offset_m", "nan"}});
}
