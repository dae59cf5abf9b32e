// The sensor and actuator models against closed forms and exact statistics (docs/sensing.md).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "../src/sim/sampled_plants.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/sensing/actuator.hpp"
#include "nhtrack/sensing/sensing.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

// a scenario whose plant sees no disturbance
Scenario quiet(double rate_hz) {
  Scenario sc = test::builtin("circle");
  sc.disturbance.enabled = false;
  sc.control.rate_hz = rate_hz;
  return sc;
}

// wheel angles of a robot moving with constant (v, w) for time t (true geometry, from 0)
WheelAngles wheels_of(const RobotParams& p, double v, double w, double t) {
  return {(v + p.half_track_m * w) * t / p.wheel_radius_m, (v - p.half_track_m * w) * t / p.wheel_radius_m};
}

}  // namespace

TEST(Encoders, QuantisationErrorIsWithinOneCount) {
  test::Rng rng(7);
  for (long cpr : {256L, 1024L, 4096L}) {
    const double q = 2.0 * kPi / static_cast<double>(cpr);
    for (int i = 0; i < 10000; ++i) {
      const double phi = rng.uniform(-1000.0, 1000.0);
      const double e = phi - Sensors::quantise(phi, cpr);
      ASSERT_GE(e, 0.0);
      ASSERT_LT(e, q * (1.0 + 1e-9));
    }
  }
  EXPECT_EQ(Sensors::quantise(1.2345, 0), 1.2345);
}

TEST(Encoders, VelocityFromQuantisedDifferencesAveragesToTheTruth) {
  // constant wheel speeds: each difference is off by less than one count over h, and the mean
  // over many samples converges to the truth (telescoping)
  RobotParams p;
  SensingSpec s;
  s.velocity = VelocitySource::kEncoders;
  s.encoders.counts_per_rev = 1024;
  const double h = 1e-3, v = 0.7, w = 0.3;
  Sensors sens(s, p, h);
  Measurement m;
  sens.start({}, {v, w}, wheels_of(p, v, w, 0.0), m);
  const double q = 2.0 * kPi / 1024.0;
  double sum_v = 0.0;
  const int n = 20000;
  for (int k = 1; k <= n; ++k) {
    sens.sample(k * h, {}, {v, w}, wheels_of(p, v, w, k * h), m);
    const double bound = p.wheel_radius_m * q / h;  // one count per period, on either wheel
    ASSERT_LE(std::abs(m.x2.v - v), bound * (1 + 1e-9));
    sum_v += m.x2.v;
  }
  EXPECT_NEAR(sum_v / n, v, 2.0 * p.wheel_radius_m * q / (n * h));
}

TEST(Encoders, LowPassIsTheExactFirstOrderStepResponse) {
  RobotParams p;
  SensingSpec s;
  s.velocity = VelocitySource::kEncoders;
  s.encoders.velocity_filter_time_constant_s = 0.02;
  const double h = 1e-3, v = 1.0;
  Sensors sens(s, p, h);
  Measurement m;
  sens.start({}, {0.0, 0.0}, {0.0, 0.0}, m);  // at rest, then a step to v at t = 0+
  for (int k = 1; k <= 100; ++k) {
    sens.sample(k * h, {}, {v, 0.0}, wheels_of(p, v, 0.0, k * h), m);
    EXPECT_NEAR(m.x2.v, v * (1.0 - std::exp(-k * h / 0.02)), 1e-12) << k;
  }
}

TEST(Odometry, ExactOnAClosedFormArcWithoutErrors) {
  RobotParams p;
  SensingSpec s;
  s.pose = PoseSource::kOdometry;
  const double h = 1e-3, v = 0.8, w = 0.45;
  const Pose q0{1.0, -2.0, 0.3};
  Sensors sens(s, p, h);
  Measurement m;
  sens.start(q0, {v, w}, wheels_of(p, v, w, 0.0), m);
  for (int k = 1; k <= 5000; ++k) {
    const double t = k * h;
    const Pose truth = test::unicycle(q0, v, w, t);
    sens.sample(t, truth, {v, w}, wheels_of(p, v, w, t), m);
    ASSERT_NEAR(m.pose.x, truth.x, 1e-10) << t;
    ASSERT_NEAR(m.pose.y, truth.y, 1e-10) << t;
    ASSERT_NEAR(m.pose.theta, truth.theta, 1e-10) << t;
  }
}

TEST(Odometry, AWheelRadiusErrorBendsTheLineAsPredicted) {
  // right radius 1 % too large: a straight line is believed to turn at
  // w = (r_R - r_L) omega / (2 R) = 0.01 r omega / (2 R)
  RobotParams p;
  SensingSpec s;
  s.pose = PoseSource::kOdometry;
  s.odometry.right_wheel_radius_error = 0.01;
  const double h = 1e-3, v = 1.0;
  Sensors sens(s, p, h);
  Measurement m;
  sens.start({}, {v, 0.0}, {0.0, 0.0}, m);
  for (int k = 1; k <= 1000; ++k) sens.sample(k * h, {}, {v, 0.0}, wheels_of(p, v, 0.0, k * h), m);
  const double omega = v / p.wheel_radius_m;
  EXPECT_NEAR(m.pose.theta, 0.01 * p.wheel_radius_m * omega / (2.0 * p.half_track_m), 1e-12);
  // a wrong sign (left error) turns the other way
  s.odometry.right_wheel_radius_error = 0.0;
  s.odometry.left_wheel_radius_error = 0.01;
  Sensors left(s, p, h);
  left.start({}, {v, 0.0}, {0.0, 0.0}, m);
  for (int k = 1; k <= 1000; ++k) left.sample(k * h, {}, {v, 0.0}, wheels_of(p, v, 0.0, k * h), m);
  EXPECT_LT(m.pose.theta, 0.0);
}

TEST(Noise, SampleStandardDeviationsWithinFivePercent) {
  RobotParams p;
  SensingSpec s;
  s.seed = 42;
  s.noise.position_sd_m = 0.01;
  s.noise.heading_sd_rad = 0.003;
  s.noise.velocity_relative_sd = 0.02;
  s.noise.angular_velocity_sd_rad_per_s = 0.05;
  Sensors sens(s, p, 1e-3);
  Measurement m;
  const int n = 100000;
  double sx = 0, sxx = 0, st = 0, stt = 0, sv = 0, svv = 0, sw = 0, sww = 0;
  const double v = 2.0, w = 0.0;
  sens.start({}, {v, w}, {}, m);
  for (int k = 1; k <= n; ++k) {
    sens.sample(k * 1e-3, {}, {v, w}, {}, m);
    sx += m.pose.x, sxx += m.pose.x * m.pose.x;
    st += m.pose.theta, stt += m.pose.theta * m.pose.theta;
    sv += m.x2.v - v, svv += (m.x2.v - v) * (m.x2.v - v);
    sw += m.x2.w, sww += m.x2.w * m.x2.w;
  }
  auto sd = [n](double a, double aa) { return std::sqrt(aa / n - (a / n) * (a / n)); };
  EXPECT_NEAR(sd(sx, sxx), 0.01, 0.05 * 0.01);
  EXPECT_NEAR(sd(st, stt), 0.003, 0.05 * 0.003);
  EXPECT_NEAR(sd(sv, svv), 0.02 * v, 0.05 * 0.02 * v);  // relative: |v| sd
  EXPECT_NEAR(sd(sw, sww), 0.05, 0.05 * 0.05);
  EXPECT_NEAR(sx / n, 0.0, 5.0 * 0.01 / std::sqrt(n));  // zero mean
}

TEST(Noise, SameSeedSameDrawsAndSourcesAreIndependentStreams) {
  NormalStream a(3, 1), b(3, 1), c(4, 1), d(3, 2);
  for (int i = 0; i < 100; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    EXPECT_NE(x, c.normal());
    EXPECT_NE(x, d.normal());
  }
}

TEST(Localization, FixesAreHeldAndArriveAfterTheirLatency) {
  RobotParams p;
  SensingSpec s;
  s.pose = PoseSource::kLocalization;
  s.localization.rate_hz = 10.0;
  s.localization.latency_s = 0.0250;
  const double h = 1e-3, v = 1.0;
  Sensors sens(s, p, h);
  Measurement m;
  sens.start({}, {v, 0.0}, {}, m);
  for (int k = 1; k <= 400; ++k) {
    const double t = k * h;
    sens.sample(t, {v * t, 0.0, 0.0}, {v, 0.0}, {}, m);
    // the fix taken at floor((t - latency) * 10) / 10, exact (no noise)
    const double taken = std::floor((t - 0.025 + 1e-9) * 10.0) / 10.0;
    EXPECT_NEAR(m.pose.x, v * std::max(taken, 0.0), 1e-12) << t;
  }
}

namespace {
// DARE X = A^T X A - A^T X B (R + B^T X B)^{-1} B^T X A + Q by the structured doubling
// algorithm (an independent solver: no Kalman recursion)
Mat3 dare_sda(const Mat3& a, const Mat3& b, const Mat3& q, const Mat3& r) {
  Mat3 ak = a, gk = b * r.inverse() * b.transpose(), hk = q;
  for (int i = 0; i < 60; ++i) {
    const Mat3 w = (Mat3::Identity() + gk * hk).inverse();
    const Mat3 a1 = ak * w * ak;
    const Mat3 g1 = gk + ak * w * gk * ak.transpose();
    const Mat3 h1 = hk + ak.transpose() * hk * w * ak;
    ak = a1, gk = g1, hk = h1;
  }
  return hk;
}
}  // namespace

TEST(FusedFilter, SteadyCovarianceOnAStraightLineMatchesTheRiccatiSolution) {
  // constant speed along theta = 0, fixes every N periods without latency: the linearisation
  // is time-invariant, the a-priori covariance at a fix converges to the DARE solution for the
  // N-period map Phi = F^N with Q_N = sum F^i G U G^T F^iT
  RobotParams p;
  SensingSpec s;
  s.pose = PoseSource::kFused;
  s.encoders.counts_per_rev = 4096;
  s.localization.rate_hz = 20.0;
  s.localization.position_sd_m = 0.001;
  // a small heading noise keeps the linearisation heading at 0 (to ~1e-5 rad): the noisy
  // estimate is where F and G are evaluated
  s.localization.heading_sd_rad = 1e-5;
  s.fused.wheel_increment_relative_sd = 0.02;
  const double h = 1e-3, v = 0.5;
  const int N = 50;
  Sensors sens(s, p, h);
  Measurement m;
  sens.start({}, {v, 0.0}, {}, m);
  // the increments: make them constant by feeding angles on the count grid
  const double q = 2.0 * kPi / 4096.0;
  const double dphi = std::round(v * h / p.wheel_radius_m / q) * q;  // whole counts per period
  Mat3 before = Mat3::Zero();
  for (int k = 1; k <= 4000 * N; ++k) {  // the y variance converges over ~1000 fixes
    const double phi = dphi * k + 0.5 * q;
    const double x = p.wheel_radius_m * phi;
    sens.sample(k * h, {x, 0.0, 0.0}, {v, 0.0}, {phi, phi}, m);
    if (k % N == N - 1) before = sens.filter().covariance();
  }
  // reference: one period's F, G, U
  const double ds = p.wheel_radius_m * dphi;
  Mat3 f = Mat3::Identity();
  f(1, 2) = ds;
  Eigen::Matrix<double, 3, 2> g;
  g << 1, 0, 0, 0.5 * ds, 0, 1;
  Mat2 j;
  j << 0.5 * p.wheel_radius_m, 0.5 * p.wheel_radius_m, p.wheel_radius_m / (2 * p.half_track_m),
      -p.wheel_radius_m / (2 * p.half_track_m);
  const double var = q * q / 6.0 + std::pow(0.02 * dphi, 2);
  const Mat2 u = j * (var * Mat2::Identity()) * j.transpose();
  Mat3 phi_n = Mat3::Identity(), q_n = Mat3::Zero();
  for (int i = 0; i < N; ++i) {
    q_n = f * q_n * f.transpose() + g * u * g.transpose();
    phi_n = f * phi_n;
  }
  const Mat3 rm = Vec3(1e-6, 1e-6, 1e-10).asDiagonal();
  const Mat3 rm_f = rm + 1e-12 * Mat3::Identity();
  const Mat3 x = dare_sda(phi_n.transpose(), Mat3::Identity(), q_n, rm_f);
  // `before` is the covariance one period before the fix's prediction: predict it once more
  const Mat3 prior = f * before * f.transpose() + g * u * g.transpose();
  if (std::getenv("NHTRACK_DEBUG")) std::cerr << prior << "\n--\n" << x << "\n";
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(prior(a, b), x(a, b), 1e-5 * x.cwiseAbs().maxCoeff()) << a << b;
  EXPECT_GT(x(0, 0), 0.0);
}

TEST(FusedFilter, ADelayedFixCorrectsThePastAndRepredicts) {
  // a fix with latency gives the same estimate as the same fix without latency once the
  // increments since have been predicted again (no noise, exact encoders)
  RobotParams p;
  for (double lat : {0.0, 0.0073}) {
    SensingSpec s;
    s.pose = PoseSource::kFused;
    s.localization.rate_hz = 10.0;
    s.localization.position_sd_m = 0.002;
    s.localization.heading_sd_rad = 0.002;
    s.localization.latency_s = lat;
    s.odometry.wheel_radius_error = 0.01;  // odometry drifts; the fixes pull it back
    s.fused.wheel_increment_relative_sd = 0.1;  // 1 % systematic over 100 increments per fix
    Sensors sens(s, p, 1e-3);
    Measurement m;
    const double v = 1.0;
    sens.start({}, {v, 0.0}, {}, m);
    for (int k = 1; k <= 3000; ++k) {
      const double t = k * 1e-3;
      sens.sample(t, {v * t, 0, 0}, {v, 0}, wheels_of(p, v, 0, t), m);
    }
    // odometry alone would be 1 % long: 3 cm at 3 m; the filter is far closer
    EXPECT_NEAR(sens.odometry_pose().x, 3.03, 1e-9);
    EXPECT_LT(std::abs(m.pose.x - 3.0), 0.012) << lat;
  }
}

TEST(Actuator, LagStepIsTheClosedFormFirstOrderResponse) {
  double a = 0.0;
  const double u = 2.0, tc = 0.01, h = 1e-3;
  double integral = 0.0;
  for (int k = 1; k <= 50; ++k) {
    const LagStep s = lag_step(a, u, tc, h);
    a = s.end;
    integral += s.mean * h;
    const double t = k * h;
    EXPECT_NEAR(a, u * (1.0 - std::exp(-t / tc)), 1e-14);
    EXPECT_NEAR(integral, u * (t - tc * (1.0 - std::exp(-t / tc))), 1e-14);
  }
  EXPECT_EQ(lag_step(0.3, 2.0, 0.0, h).end, 2.0);
}

TEST(Actuator, TorqueQuantisationRoundsToTheNearestStep) {
  EXPECT_DOUBLE_EQ(quantise_torque(0.26, 0.1), 0.30000000000000004);
  EXPECT_DOUBLE_EQ(quantise_torque(-0.24, 0.1), -0.2);
  EXPECT_EQ(quantise_torque(0.2345, 0.0), 0.2345);
  test::Rng rng(3);
  for (int i = 0; i < 1000; ++i) {
    const double x = rng.uniform(-10, 10);
    EXPECT_LE(std::abs(quantise_torque(x, 0.05) - x), 0.025 + 1e-12);
  }
}

namespace {
// the ideal plant driven with constant wheel torques for time T
detail::IdealPlant drive(Scenario& sc, double tr, double tl, double T, double seg = 0.01) {
  detail::IdealPlant plant(sc);
  std::string err;
  const WheelTorques wt{tr, tl};
  const Vec2 tb = generalized_from_wheel_torques(sc.robot, wt);
  for (double t = 0; t < T - 1e-12; t += seg) EXPECT_EQ(plant.advance(t, t + seg, tb, wt, err), Status::kOk) << err;
  return plant;
}
}  // namespace

TEST(Actuator, PlantLagGivesTheClosedFormVelocity) {
  Scenario sc = quiet(100.0);
  sc.initial_state = {};
  sc.actuator.time_constant_s = 0.05;
  const double u = 0.3, T = 0.2;
  const detail::IdealPlant plant = drive(sc, u, u, T);
  ASSERT_EQ(plant.mode(), detail::IdealPlant::Mode::kSmooth);
  // M dv/dt = 2 tau_a / r, tau_a = u (1 - e^{-t/T_c})
  const double tc = 0.05, M = sc.robot.mass_kg, r = sc.robot.wheel_radius_m;
  EXPECT_NEAR(plant.velocity().v, 2 * u / (r * M) * (T - tc * (1 - std::exp(-T / tc))), 1e-9);
}

TEST(Actuator, ViscousWheelFrictionReachesTheClosedFormSteadySpeed) {
  Scenario sc = quiet(100.0);
  sc.initial_state = {};
  sc.actuator.viscous_friction_n_m_s = 0.05;
  const double u = 0.1;
  const detail::IdealPlant plant = drive(sc, u, u, 60.0, 0.1);
  // tau = b omega at steady state: v = u r / b
  EXPECT_NEAR(plant.velocity().v, u * sc.robot.wheel_radius_m / 0.05, 1e-6);
}

TEST(Actuator, CoulombFrictionBreaksAwayAtItsLevelAndDoesNotCreepBelow) {
  Scenario sc = quiet(100.0);
  sc.initial_state = {};
  sc.actuator.coulomb_friction_n_m = 0.2;
  {
    const detail::IdealPlant plant = drive(sc, 0.199, 0.199, 5.0);
    ASSERT_EQ(plant.mode(), detail::IdealPlant::Mode::kCoulomb);
    EXPECT_EQ(plant.velocity().v, 0.0);  // not 1e-9: exactly at rest
    EXPECT_EQ(plant.pose().x, 0.0);
    // opposite torques below the level: no turning either
    const detail::IdealPlant turn = drive(sc, 0.15, -0.15, 5.0);
    EXPECT_EQ(turn.velocity().w, 0.0);
  }
  {
    // above: M dv/dt = 2 (u - c) / r exactly (semi-implicit Euler is exact for a constant rate)
    const double u = 0.25, T = 2.0;
    const detail::IdealPlant plant = drive(sc, u, u, T);
    EXPECT_NEAR(plant.velocity().v, 2 * (u - 0.2) / (sc.robot.wheel_radius_m * sc.robot.mass_kg) * T, 1e-9);
  }
  {
    // one wheel pushed, the other free: the robot turns; the pushed wheel's net torque beyond
    // what reaches the other wheel decides; check the direction (right wheel forward turns left)
    const detail::IdealPlant plant = drive(sc, 0.6, 0.0, 1.0);
    EXPECT_GT(plant.velocity().w, 0.0);
  }
}

TEST(Actuator, CoulombImpulseSatisfiesCoulombsLaw) {
  test::Rng rng(11);
  for (int i = 0; i < 2000; ++i) {
    Mat2 b;
    const double a = rng.uniform(0.1, 2), c = rng.uniform(-0.09, 0.09);
    b << a, c, c, rng.uniform(0.1, 2);
    const Vec2 free(rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double lim = rng.uniform(0.01, 1);
    const Vec2 p = coulomb_impulse(b, free, lim);
    const Vec2 om = free + b * p;
    for (int k = 0; k < 2; ++k) {
      ASSERT_LE(std::abs(p(k)), lim * (1 + 1e-9));
      if (std::abs(p(k)) < lim * (1 - 1e-9)) ASSERT_NEAR(om(k), 0.0, 1e-9);  // stick
      else ASSERT_LE(p(k) * om(k), 1e-12);                                   // opposes slip
    }
  }
}

TEST(Latency, DelayIsExactToTheSampleAndBetween) {
  // the command computed at t = 0 is first applied at the latency; before it, zero torque
  for (double lat_periods : {2.0, 2.5}) {
    Scenario sc = quiet(100.0);
    sc.initial_state = {0.0, 0.0, 0.0, 0.0, 0.0};
    sc.duration_s = 0.05;
    sc.output_dt_s = 0.01;
    const double h = 0.01;
    sc.control.latency_s = lat_periods * h;
    const SimResult r = simulate(sc);
    ASSERT_EQ(r.summary.status, Status::kOk);
    const double f0 = r.trace[0].tau_bar(0);
    ASSERT_GT(std::abs(f0), 1e-3);
    const double M = sc.robot.mass_kg;
    for (const TraceRow& row : r.trace) {
      const double t = row.t;
      if (t <= sc.control.latency_s + 1e-12) {
        EXPECT_EQ(row.x2.v, 0.0) << t;
      } else if (t <= sc.control.latency_s + h + 1e-12) {
        // only the t = 0 command has acted, for t - latency
        EXPECT_NEAR(row.x2.v, f0 / M * (t - sc.control.latency_s), 1e-12) << t;
      }
    }
  }
}

TEST(Sensing, DefaultsLeaveTheLoopExactlyAsBefore) {
  // a seed alone (truth) changes nothing, bit for bit
  Scenario a = test::builtin("circle");
  a.control.rate_hz = 500.0;
  Scenario b = a;
  b.sensing.seed = 99;
  const Summary sa = simulate(a, {false}).summary, sb = simulate(b, {false}).summary;
  for (std::size_t i = 0; i < kStateSize; ++i) EXPECT_EQ(sa.final_state[i], sb.final_state[i]);
  EXPECT_FALSE(sb.sensed);
}

TEST(Sensing, SameSeedSameRunOtherSeedOtherRun) {
  Scenario sc = test::builtin("circle");
  sc.control.rate_hz = 500.0;
  sc.duration_s = 5.0;
  sc.sensing.noise.position_sd_m = 0.001;
  sc.sensing.seed = 1;
  const Summary a = simulate(sc, {false}).summary, b = simulate(sc, {false}).summary;
  sc.sensing.seed = 2;
  const Summary c = simulate(sc, {false}).summary;
  EXPECT_EQ(a.final_state[0], b.final_state[0]);
  EXPECT_NE(a.final_state[0], c.final_state[0]);
  EXPECT_TRUE(a.sensed);
  // the believed error includes the noise; the true one is judged
  EXPECT_GT(a.believed_rms_error.x_e, 0.0);
}

TEST(Sensing, BadInputNamesTheField) {
  auto msg = [](auto f) {
    Scenario sc = test::builtin("circle");
    sc.control.rate_hz = 100.0;
    f(sc);
    try {
      sc.validate();
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(msg([](Scenario& s) { s.sensing.noise.position_sd_m = -1; }),
            "sensing.noise.position_sd_m: -1: must be finite and >= 0");
  EXPECT_EQ(msg([](Scenario& s) { s.control.latency_s = 1.5; }),
            "control.latency_s: 1.5: must be between 0 and 1 s");
  EXPECT_EQ(msg([](Scenario& s) { s.control.latency_s = -0.001; }),
            "control.latency_s: -0.001: must be between 0 and 1 s");
  EXPECT_EQ(msg([](Scenario& s) { s.sensing.localization.rate_hz = 200; }),
            "sensing.localization.rate_hz: 200: must not exceed control.rate_hz = 100 (fixes are "
            "taken at control samples)");
  EXPECT_EQ(msg([](Scenario& s) { s.sensing.pose = PoseSource::kFused; }),
            "sensing.localization.rate_hz: 0: must be > 0 for sensing.pose fused");
  EXPECT_EQ(msg([](Scenario& s) {
              s.control.rate_hz = 0;
              s.actuator.coulomb_friction_n_m = 0.1;
            }),
            "actuator.coulomb_friction_n_m: 0.1: needs the sampled-data loop: set control.rate_hz "
            "(10 to 10000 Hz)");
}
