// Issue 17: the robust adaptive laws, wheel friction in the regressor and bounded commands,
// checked against their closed forms and identities (docs/derivation.md sections 15-16), and
// the mechanism of the noise drift against its prediction.
#include <gtest/gtest.h>

#include <cmath>

#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/control/velocity_controller.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/model/robot.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

constexpr double kR = 0.1, kHalfTrack = 0.25;

AdaptiveTorqueParams wheel_params() {
  AdaptiveTorqueParams p;
  p.wheel_friction.enabled = true;
  p.wheel_friction.sign_smoothing_rad_per_s = 0.2;
  return p.with_geometry(kR, kHalfTrack);
}

std::string error_of(const AdaptiveTorqueParams& p) {
  const std::string e = test::invalid_input_of([&] { p.validate(); });
  return e == "(accepted)" ? "" : e;
}

// the soft clip as docs/derivation.md section 16 states it, written here independently
double clip(double u, double lim) {
  const double b = lim / 2;
  if (std::abs(u) <= b) return u;
  return (u > 0 ? 1 : -1) * (b + b * std::tanh((std::abs(u) - b) / b));
}

}  // namespace

// Y_f (c, d) is the loss of c sgn(omega_j) + d omega_j at each wheel, mapped to (force, yaw
// torque) as the robot maps wheel torques; at commanded = true speeds far above omega_s.
TEST(WheelFriction, RegressorColumnsAreTheWheelLossesInGeneralizedForces) {
  const AdaptiveTorqueController c(wheel_params());
  RobotParams robot;
  robot.wheel_radius_m = kR;
  robot.half_track_m = kHalfTrack;
  test::Rng rng(171);
  for (int i = 0; i < 200; ++i) {
    const double v = rng.uniform(-2, 2), w = rng.uniform(-3, 3);
    const double om_r = (v + kHalfTrack * w) / kR, om_l = (v - kHalfTrack * w) / kR;
    if (std::abs(om_r) < 5 || std::abs(om_l) < 5) continue;  // tanh(om / 0.2) = sgn to 1e-21
    VelocityCommand cmd{v, w, rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const Mat24 y = c.regressor({v, w}, cmd);
    const double cc = rng.uniform(0, 0.5), dd = rng.uniform(0, 0.1);
    const WheelTorques loss{cc * std::copysign(1.0, om_r) + dd * om_r,
                            cc * std::copysign(1.0, om_l) + dd * om_l};
    const Vec2 want = generalized_from_wheel_torques(robot, loss);
    const Vec2 got = y.col(2) * cc + y.col(3) * dd;
    EXPECT_NEAR(got(0), want(0), 1e-12 * (1 + std::abs(want(0)))) << i;
    EXPECT_NEAR(got(1), want(1), 1e-12 * (1 + std::abs(want(1)))) << i;
    // the M, I columns are the paper's
    EXPECT_EQ(y(0, 0), cmd.v_dot);
    EXPECT_EQ(y(1, 1), cmd.w_dot);
  }
}

TEST(WheelFriction, ColumnsTakeTheCommandedMotionWithASmoothSign) {
  const AdaptiveTorqueController c(wheel_params());
  // commanded straight ahead at 0.01 m/s (0.1 rad/s at the wheels: half of omega_s), robot
  // measured going backwards: the sign is the commanded one, smooth, and no measured v enters
  const VelocityCommand cmd{0.01, 0.0, 0.0, 0.0};
  const Mat24 y = c.regressor({-0.5, 0.3}, cmd);
  EXPECT_NEAR(y(0, 2), 2 * std::tanh(0.5) / kR, 1e-15);
  EXPECT_NEAR(y(1, 2), 0.0, 1e-15);
  EXPECT_NEAR(y(0, 3), 2 * 0.01 / (kR * kR), 1e-15);
  EXPECT_NEAR(y(1, 3), 0.0, 1e-15);
  // a pure turn: the wheels' signs are opposite, the force column cancels
  const Mat24 t = c.regressor({0, 0}, {0.0, 1.0, 0.0, 0.0});
  EXPECT_NEAR(t(0, 2), 0.0, 1e-15);
  EXPECT_NEAR(t(1, 2), 2 * kHalfTrack * std::tanh(2.5 / 0.2) / kR, 1e-12);
  EXPECT_NEAR(t(1, 3), 2 * kHalfTrack * kHalfTrack / (kR * kR), 1e-12);
}

TEST(WheelFriction, BadInputIsNamed) {
  AdaptiveTorqueParams p = wheel_params();
  p.model_friction = true;
  EXPECT_EQ(error_of(p),
            "torque_controller.wheel_friction.enabled: true: cannot be combined with "
            "torque_controller.model_friction: true (both use Theta_hat[2], Theta_hat[3])");
  p = wheel_params();
  p.wheel_friction.sign_smoothing_rad_per_s = 0.0;
  EXPECT_EQ(error_of(p),
            "torque_controller.wheel_friction.sign_smoothing_rad_per_s: 0: must be finite and > 0");
  AdaptiveTorqueParams q;
  q.wheel_friction.enabled = true;  // no geometry
  EXPECT_NE(error_of(q).find("need the robot's wheel_radius_m and half_track_m"), std::string::npos);
}

// sigma-modification: the rate is the paper's minus sigma (Theta_hat - theta0), and the
// Lyapunov cross term is exactly -sigma Theta_tilde^T Gamma (Theta_hat - theta0)
TEST(RobustAdaptation, SigmaLeakageIdentity) {
  AdaptiveTorqueParams p;
  p.gamma.topLeftCorner<2, 2>() = Vec2(2.0, 0.5).asDiagonal();
  p.robust.leakage = Leakage::kSigma;
  p.robust.sigma_per_s = 0.05;
  p.robust.theta0 = Vec4(12, 6, 0, 0);
  const AdaptiveTorqueController c(p);
  AdaptiveTorqueParams plain = p;
  plain.robust = {};
  const AdaptiveTorqueController c0(plain);
  test::Rng rng(172);
  const Vec4 theta(10, 5, 0, 0);  // true
  for (int i = 0; i < 300; ++i) {
    const Mat24 y = c.regressor({0, 0}, {0, 0, rng.uniform(-2, 2), rng.uniform(-2, 2)});
    const Vec2 e(rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Vec4 th(rng.uniform(0, 30), rng.uniform(0, 15), 0, 0);
    Vec4 r, r0;
    Vec4 m, m0;
    c.rates(y, e, th, Vec4::Zero(), r, m);
    c0.rates(y, e, th, Vec4::Zero(), r0, m0);
    EXPECT_NEAR((r - r0 + 0.05 * (th - p.robust.theta0)).norm(), 0.0, 1e-14);
    const Vec2 tt = (th - theta).head<2>();
    const double cross = tt.dot(p.gamma.topLeftCorner<2, 2>() * r.head<2>()) + e.dot(y.leftCols<2>() * tt);
    EXPECT_NEAR(cross, -0.05 * tt.dot(p.gamma.topLeftCorner<2, 2>() * (th - p.robust.theta0).head<2>()),
                1e-12);
    EXPECT_EQ(m, m0);  // the internal model is not modified
  }
}

TEST(RobustAdaptation, EModificationScalesWithTheWheelSpeedNormOfE) {
  AdaptiveTorqueParams p;
  p.robust.leakage = Leakage::kEModification;
  p.robust.e_modification_per_m = 0.3;
  p.robust.theta0 = Vec4(12, 6, 0, 0);
  const AdaptiveTorqueController c(p.with_geometry(kR, kHalfTrack));
  const Vec2 e(0.3, 1.6);  // |e|_w = hypot(0.3, 0.25 * 1.6) = 0.5 m/s
  const Vec4 th(8, 4, 0, 0);
  Vec4 r;
  Vec4 m;
  c.rates(Mat24::Zero(), e, th, Vec4::Zero(), r, m);  // no excitation: the leakage alone
  EXPECT_NEAR(r(0), -0.3 * 0.5 * (8 - 12), 1e-14);
  EXPECT_NEAR(r(1), -0.3 * 0.5 * (4 - 6), 1e-14);
  c.rates(Mat24::Zero(), Vec2::Zero(), th, Vec4::Zero(), r, m);
  EXPECT_EQ(r(0), 0.0);  // no leakage at e = 0
}

TEST(RobustAdaptation, ContinuousDeadZoneAndExcitationGate) {
  AdaptiveTorqueParams p;
  p.robust.dead_zone_m_per_s = 0.1;
  const AdaptiveTorqueController dz(p.with_geometry(kR, kHalfTrack));
  AdaptiveTorqueParams plain;
  const AdaptiveTorqueController c0(plain);
  Mat24 y = Mat24::Zero();
  y(0, 0) = 1.5;
  y(1, 1) = -0.7;
  Vec4 r, r0;
  Vec4 m;
  // inside the dead zone: frozen
  dz.rates(y, Vec2(0.06, 0.3), Vec4::Zero(), Vec4::Zero(), r, m);  // |e|_w = hypot(.06,.075) < .1
  EXPECT_EQ(r.head<2>(), Vec2::Zero());
  // outside: scaled by 1 - d0/|e|_w
  const Vec2 e(0.3, 1.6);  // |e|_w = 0.5
  dz.rates(y, e, Vec4::Zero(), Vec4::Zero(), r, m);
  c0.rates(y, e, Vec4::Zero(), Vec4::Zero(), r0, m);
  EXPECT_NEAR((r.head<2>() - 0.8 * r0.head<2>()).norm(), 0.0, 1e-15);

  AdaptiveTorqueParams g;
  g.robust.excitation_threshold = Vec2(1.0, 0.5);
  const AdaptiveTorqueController gate(g);
  for (double a : {0.5, 1.0, 1.5, 2.0, 3.0}) {
    y(0, 0) = a;
    y(1, 1) = -a / 2;
    gate.rates(y, e, Vec4::Zero(), Vec4::Zero(), r, m);
    c0.rates(y, e, Vec4::Zero(), Vec4::Zero(), r0, m);
    const double want = std::clamp(a - 1.0, 0.0, 1.0);  // clamp(|y| / a_v - 1, 0, 1)
    EXPECT_NEAR(r(0), want * r0(0), 1e-15) << a;
    EXPECT_NEAR(r(1), want * r0(1), 1e-15) << a;
  }
}

TEST(RobustAdaptation, BadInputIsNamed) {
  AdaptiveTorqueParams p;
  p.robust.leakage = Leakage::kSigma;
  EXPECT_EQ(error_of(p),
            "torque_controller.robust.sigma_per_s: (missing): must be > 0 with "
            "torque_controller.robust.leakage: sigma");
  p.robust.sigma_per_s = 0.01;
  EXPECT_EQ(error_of(p),
            "torque_controller.robust.theta0: (missing): is required with a leakage: the nominal "
            "estimate it pulls toward (2 entries, not 0 unless 0 is nominal), unless "
            "torque_controller.nominal_mass_kg and nominal_yaw_inertia_kg_m2 are given (theta0 is then "
            "(M_nom, I_nom, 0, 0))");
  p.robust.sigma_per_s = -1;
  EXPECT_EQ(error_of(p), "torque_controller.robust.sigma_per_s: -1: must be finite and >= 0");
  AdaptiveTorqueParams q;
  q.robust.sigma_per_s = 0.1;
  EXPECT_EQ(error_of(q),
            "torque_controller.robust.sigma_per_s: 0.1: is used only with "
            "torque_controller.robust.leakage: sigma or e_modification");
  AdaptiveTorqueParams d;
  d.robust.dead_zone_m_per_s = 0.1;  // no geometry for |e|_w
  EXPECT_NE(error_of(d).find("(no geometry)"), std::string::npos);
  AdaptiveTorqueParams x;
  x.robust.excitation_threshold = Vec2(0.1, -1);
  EXPECT_EQ(error_of(x),
            "torque_controller.robust.excitation_threshold: [0.1, -1]: must be [a_v m/s^2, a_w "
            "rad/s^2], finite and >= 0");
}

// the bounded law's rate against a central difference, far from the reference, and its bounds
TEST(BoundedCommands, RateMatchesCentralDifferenceAndTheFeedbackIsBounded) {
  PaperControllerParams p;
  p.max_feedback_speed_m_per_s = 1.0;
  p.max_feedback_turn_rate_rad_per_s = 2.0;
  const PaperVelocityController c(p);
  const Reference ref = Reference::parallel_parking(5, 4, 0.1);
  test::Rng rng(173);
  int clipped = 0;
  for (int i = 0; i < 500; ++i) {
    const double t = rng.uniform(0.2, 15.5);
    const ReferenceSample r = ref.sample(t, 0);
    const Pose q{r.x + rng.uniform(-25, 25), r.y + rng.uniform(-25, 25), r.theta + rng.uniform(-3, 3)};
    const Velocity x2{rng.uniform(-2, 2), rng.uniform(-1.5, 1.5)};
    VelocityCommand cmd;
    c.compute(t, q, x2, r, cmd);
    const double h = 1e-5;
    auto at = [&](double s) {
      return c.command(t + s, test::unicycle(q, x2.v, x2.w, s), ref.sample(t + s, 0));
    };
    const Velocity p1 = at(h), m1 = at(-h), p2 = at(h / 4), m2 = at(-h / 4);
    // Richardson: (4 D(h/4)... ) removes the h^2 term of the central difference
    const double dv = (16 * (p2.v - m2.v) / (h / 2) - (p1.v - m1.v) / (2 * h)) / 15;
    const double dw = (16 * (p2.w - m2.w) / (h / 2) - (p1.w - m1.w) / (2 * h)) / 15;
    EXPECT_NEAR(cmd.v_dot, dv, 1e-6 * (1 + std::abs(cmd.v_dot))) << i;
    EXPECT_NEAR(cmd.w_dot, dw, 1e-6 * (1 + std::abs(cmd.w_dot))) << i;
    const PaperInternals in = c.internals(t, q, r);
    const double fb_v = cmd.v - r.v * std::cos(in.x0);
    EXPECT_LE(std::abs(fb_v), 1.0 + 1e-12) << i;  // < 1 in exact arithmetic
    EXPECT_NEAR(fb_v, -clip(4.0 * in.x2, 1.0), 1e-12) << i;
    EXPECT_NEAR(cmd.w - r.w - in.beta / in.alpha, clip(4.0 * in.xbar0, 2.0), 1e-9) << i;
    if (std::abs(4.0 * in.x2) > 0.5) ++clipped;
  }
  EXPECT_GT(clipped, 400);  // the far states do exercise the clip
}

// along the kinematic loop: dxbar0/dt = -alpha clip(k1 xbar0) and
// d/dt (x1^2 + x2^2)/2 = -x2 clip(k0 x2) + x1 v_r sin x0 (the sector form of the paper's proof)
TEST(BoundedCommands, SectorIdentitiesAlongTheKinematicLoop) {
  PaperControllerParams p;
  p.max_feedback_speed_m_per_s = 0.8;
  p.max_feedback_turn_rate_rad_per_s = 1.5;
  const PaperVelocityController c(p);
  const Reference ref = Reference::parallel_parking(5, 4, 0.1);
  test::Rng rng(174);
  for (int i = 0; i < 300; ++i) {
    const double t = rng.uniform(0.2, 15.5);
    const ReferenceSample r = ref.sample(t, 0);
    const Pose q{r.x + rng.uniform(-10, 10), r.y + rng.uniform(-10, 10), r.theta + rng.uniform(-3, 3)};
    const Velocity star = c.command(t, q, r);
    const PaperInternals in = c.internals(t, q, r);
    const double h = 1e-5;
    auto internals_at = [&](double s) {
      return c.internals(t + s, test::unicycle(q, star.v, star.w, s), ref.sample(t + s, 0));
    };
    const PaperInternals a = internals_at(h), b = internals_at(-h);
    EXPECT_NEAR((a.xbar0 - b.xbar0) / (2 * h), -in.alpha * clip(4.0 * in.xbar0, 1.5), 1e-6) << i;
    const double dv = ((a.x1 * a.x1 + a.x2 * a.x2) - (b.x1 * b.x1 + b.x2 * b.x2)) / (4 * h);
    EXPECT_NEAR(dv, -in.x2 * clip(4.0 * in.x2, 0.8) + in.x1 * r.v * std::sin(in.x0), 1e-6) << i;
  }
}

TEST(BoundedCommands, ExactlyThePaperLawNearTheReferenceAndUnboundedByDefault) {
  PaperControllerParams bounded;
  bounded.max_feedback_speed_m_per_s = 100.0;
  bounded.max_feedback_turn_rate_rad_per_s = 100.0;
  const PaperVelocityController cb(bounded), cp(PaperControllerParams{});
  const Reference ref = Reference::parallel_parking(5, 4, 0.1);
  test::Rng rng(175);
  for (int i = 0; i < 100; ++i) {
    const double t = rng.uniform(0.2, 15.5);
    const ReferenceSample r = ref.sample(t, 0);
    const Pose q{r.x + rng.uniform(-1, 1), r.y + rng.uniform(-1, 1), r.theta + rng.uniform(-1, 1)};
    VelocityCommand a, b;
    cb.compute(t, q, {0.3, 0.1}, r, a);
    cp.compute(t, q, {0.3, 0.1}, r, b);
    EXPECT_EQ(a.v, b.v);
    EXPECT_EQ(a.w, b.w);
    EXPECT_EQ(a.v_dot, b.v_dot);
    EXPECT_EQ(a.w_dot, b.w_dot);
  }
  PaperControllerParams bad;
  bad.max_feedback_speed_m_per_s = 0.0;
  try {
    bad.validate();
    ADD_FAILURE() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "velocity_controller.max_feedback_speed_m_per_s: 0: must be > 0 (or absent: unbounded)");
  }
}

// The mechanism of the drift (docs/derivation.md section 15): with white noise of sd s on the
// measured v, dM_hat/dt = k0 s^2 / Gamma_M on average; the decorrelated regressor velocity
// removes it. A circle on the ideal plant at 1 kHz, perfect pose, noise on v only, the
// adaptation of I and the internal model unaffected.
TEST(RobustAdaptation, NoiseDriftMatchesItsPredictionAndTheDecorrelatedRegressorRemovesIt) {
  auto drift = [](double tau_r) {
    Scenario sc = test::builtin("circle");
    sc.duration_s = 300;
    sc.output_dt_s = 1.0;
    sc.goal.drift_window_s = 200;
    sc.control.rate_hz = 1000;
    sc.control.estimator_update = EstimatorUpdate::kExactHold;
    sc.sensing.noise.velocity_sd_m_per_s = 0.03;
    sc.sensing.seed = 3;
    sc.torque_controller.robust.regressor_velocity_time_constant_s = tau_r;
    const Summary s = simulate(sc, {false}).summary;
    EXPECT_EQ(s.status, Status::kOk) << s.message;
    return s.estimate_drift_per_h(0);
  };
  const double predicted = 3600.0 * 4.0 * 0.03 * 0.03 / 1.0;  // k0 s^2 / Gamma_M [kg/h]
  const double paper = drift(0.0), decorrelated = drift(0.02);
  EXPECT_NEAR(paper, predicted, 0.25 * predicted) << "paper regressor";
  EXPECT_LT(std::abs(decorrelated), 0.1 * predicted) << "decorrelated";
}

// field_park ends within 1 cm and 0.01 rad, within its corridor and swing bound, with its
// friction and with Coulomb 0.3 + viscous 0.05 N m s per wheel (the faithful park_parallel ends
// tens of centimetres off there, docs/robustness.md)
TEST(FieldScenarios, FieldParkEndsWithinACentimetreAlsoWithHighFriction) {
  for (const auto& [coulomb, viscous] : {std::pair{0.1, 0.02}, std::pair{0.3, 0.05}}) {
    Scenario sc = test::builtin("field_park");
    sc.actuator.coulomb_friction_n_m = coulomb;
    sc.actuator.viscous_friction_n_m_s = viscous;
    Summary s = simulate(sc, {false}).summary;
    judge_outcome(sc, s);
    ASSERT_EQ(s.status, Status::kOk) << s.message;
    EXPECT_EQ(s.outcome, Outcome::kConverged) << coulomb;
    EXPECT_LE(s.convergence.max_position_error_m, 0.01) << coulomb;
    EXPECT_LE(s.convergence.max_heading_error_rad, 0.01) << coulomb;
    // and gets there like park_parallel (issue 18): inside the corridor, no swing (the polar
    // final approach it had before swung 2.3 rad)
    EXPECT_LE(s.corridor_max_path_distance_m, sc.goal.corridor_m) << coulomb;
    EXPECT_LE(s.swing_max_heading_excursion_rad, sc.goal.max_swing_rad) << coulomb;
  }
}

// a start 25 m off the circle: the bounded commands keep the wheel torque plausible
TEST(FieldScenarios, FarStartTorqueStaysBelow100NmWithTheRecommendedOptions) {
  Scenario sc = test::builtin("field_circle");
  sc.duration_s = 30;
  sc.initial_state.x_m = 25.0;
  sc.sensing = SensingSpec{};  // the ideal plant's torque, without the sensors' noise
  Summary s = simulate(sc, {false}).summary;
  ASSERT_EQ(s.status, Status::kOk) << s.message;
  const double peak = std::max(s.peak_abs_wheel_torque.right_n_m, s.peak_abs_wheel_torque.left_n_m);
  EXPECT_LE(peak, 100.0);
  // the faithful law from the same start asks for far more
  Scenario f = test::builtin("circle");
  f.duration_s = 5;
  f.initial_state.x_m = 25.0;
  const Summary sf = simulate(f, {false}).summary;
  EXPECT_GT(std::max(sf.peak_abs_wheel_torque.right_n_m, sf.peak_abs_wheel_torque.left_n_m), 10 * peak);
}
