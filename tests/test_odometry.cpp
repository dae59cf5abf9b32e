// The robot's odometry from encoder counts and its fused pose filter (control/odometry.hpp,
// control/pose_filter.hpp), against closed forms computed here: an arc of constant curvature
// read as counts, counter wrap-around, the signs of the motion, the filter's correction of a
// late fix, its ring's limits, and the parameter checks' messages. (The same messages without
// exceptions: controller_noexcept_test.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "nhtrack/control/odometry.hpp"
#include "nhtrack/control/pose_filter.hpp"

using namespace nhtrack;

namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;

// the message of the InvalidInput that f throws ("" when it throws none)
template <class F>
std::string message_of(F f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

OdometryParams params(double rr, double rl, double half_track, std::int64_t cpr, int bits = 32) {
  OdometryParams p;
  p.wheel_radius_right_m = rr;
  p.wheel_radius_left_m = rl;
  p.half_track_m = half_track;
  p.counts_per_rev = cpr;
  p.counter_bits = bits;
  return p;
}

}  // namespace

// Whole counts per period on each wheel: the motion is an arc of constant curvature exactly,
// x = x0 + rho (sin(th0 + th) - sin th0), y = y0 + rho (cos th0 - cos(th0 + th)), th = k dth,
// rho = ds / dth, from the wheels' increments dphi_i = 2 pi dn_i / c; the velocities are the
// increments over each (jittering) measured period.
TEST(Odometry, WholeCountsPerPeriodFollowTheClosedFormArc) {
  const double rr = 0.101, rl = 0.099, R = 0.26;
  const std::int64_t cpr = 4096, dn_r = 37, dn_l = 23;
  Odometry odo(params(rr, rl, R, cpr));
  const Pose q0{1.5, -0.5, 0.7};
  const std::int64_t n0_r = 123456, n0_l = -98765;
  odo.reset(q0, n0_r, n0_l);
  const double dphi_r = kTwoPi * dn_r / cpr, dphi_l = kTwoPi * dn_l / cpr;
  const double ds = 0.5 * (rr * dphi_r + rl * dphi_l), dth = (rr * dphi_r - rl * dphi_l) / (2 * R);
  const double rho = ds / dth;
  OdometryStep step;
  for (int k = 1; k <= 2000; ++k) {
    const double dt = 0.01 + 0.002 * std::sin(0.37 * k);  // a jittering loop
    ASSERT_EQ(odo.update(n0_r + k * dn_r, n0_l + k * dn_l, dt, step), Status::kOk);
    EXPECT_EQ(step.dcounts_right, dn_r);
    EXPECT_EQ(step.dcounts_left, dn_l);
    EXPECT_NEAR(step.dphi_right_rad, dphi_r, 1e-15);
    EXPECT_NEAR(step.dphi_left_rad, dphi_l, 1e-15);
    EXPECT_NEAR(step.velocity.v, ds / dt, 1e-12);
    EXPECT_NEAR(step.velocity.w, dth / dt, 1e-12);
    const double th = k * dth;
    EXPECT_NEAR(step.pose.x, q0.x + rho * (std::sin(q0.theta + th) - std::sin(q0.theta)), 1e-10) << k;
    EXPECT_NEAR(step.pose.y, q0.y + rho * (std::cos(q0.theta) - std::cos(q0.theta + th)), 1e-10) << k;
    EXPECT_NEAR(step.pose.theta, q0.theta + th, 1e-11) << k;
  }
  EXPECT_GT(2000 * dth, kTwoPi);  // more than a full turn
}

// Any arc (v, w) read by encoders: n_i(t) = floor(phi_i(t) c / 2 pi), phi_R = (v + R w) t / r_R,
// phi_L = (v - R w) t / r_L. The counts lag the angles by less than one count, so the heading is
// within e_th = (r_R + r_L) q / (4 R) of the arc's (q = 2 pi / c) at every sample (r_R = r_L),
// and the position within L e_th + r q (1 + w T): the heading's error over the path's length
// L, and the arc length's quantisation (< r q) turned through the arc's angle w T. (The counts
// are exact here but the bound is loose; the arc's closed form at whole counts per period, to
// 1e-10, is the test above.)
TEST(Odometry, CountsOfAConstantCurvatureArcMatchTheClosedForm) {
  const double rr = 0.1, rl = 0.1, R = 0.25, v = 0.6, w = 0.35, h = 0.01;
  const std::int64_t cpr = 1 << 16;
  Odometry odo(params(rr, rl, R, cpr));
  odo.reset({0.0, 0.0, 0.0}, 0, 0);
  const double q = kTwoPi / cpr;
  const double e_th = (rr + rl) * q / (4 * R);
  OdometryStep step;
  double worst_pos = 0.0, worst_th = 0.0;
  const int n = 3000;  // 30 s: 10.5 rad, 18 m
  for (int k = 1; k <= n; ++k) {
    const double t = k * h;
    const auto nr = static_cast<std::int64_t>(std::floor((v + R * w) * t / rr / q));
    const auto nl = static_cast<std::int64_t>(std::floor((v - R * w) * t / rl / q));
    ASSERT_EQ(odo.update(nr, nl, h, step), Status::kOk);
    const double th = w * t;
    worst_th = std::max(worst_th, std::abs(step.pose.theta - th));
    worst_pos = std::max(worst_pos, std::hypot(step.pose.x - v / w * std::sin(th),
                                               step.pose.y - v / w * (1.0 - std::cos(th))));
  }
  EXPECT_LE(worst_th, e_th);
  EXPECT_LE(worst_pos, v * n * h * e_th + rr * q * (1.0 + w * n * h));
  EXPECT_GT(worst_pos, 0.0);  // the counts are coarser than the arc: the bound is not vacuous
  EXPECT_NEAR(step.velocity.v, v, rr * q / h);  // less than a count per wheel over one period
  EXPECT_NEAR(step.velocity.w, w, rr * q / (R * h));
}

// A 32-bit counter read as int32 wraps from INT32_MAX to INT32_MIN, read as uint32 from
// 0xFFFFFFFF to 0; a 16-bit timer from 65535 to 0; a 64-bit one from INT64_MAX to INT64_MIN.
TEST(Odometry, CounterWrapAroundGivesTheTrueIncrement) {
  const std::int64_t imax = std::numeric_limits<std::int32_t>::max();
  const std::int64_t imin = std::numeric_limits<std::int32_t>::min();
  EXPECT_EQ(Odometry::count_increment(imin + 4, imax - 5, 32), 10);
  EXPECT_EQ(Odometry::count_increment(imax - 5, imin + 4, 32), -10);
  EXPECT_EQ(Odometry::count_increment(imin, imax, 32), 1);
  EXPECT_EQ(Odometry::count_increment(4, 0xFFFFFFFA, 32), 10);
  EXPECT_EQ(Odometry::count_increment(0xFFFFFFFA, 4, 32), -10);
  EXPECT_EQ(Odometry::count_increment(4, 65530, 16), 10);
  EXPECT_EQ(Odometry::count_increment(65530, 4, 16), -10);
  EXPECT_EQ(Odometry::count_increment(100, 40, 16), 60);
  // half the range is the limit: +2^(b-1) - 1 forward, -2^(b-1) backward
  EXPECT_EQ(Odometry::count_increment(32767, 0, 16), 32767);
  EXPECT_EQ(Odometry::count_increment(32768, 0, 16), -32768);
  EXPECT_EQ(Odometry::count_increment(std::numeric_limits<std::int64_t>::min(),
                                      std::numeric_limits<std::int64_t>::max(), 64), 1);

  // the pose through a wrap is the pose without one: int32 readings from INT32_MAX - 3000 up
  Odometry wrapped(params(0.1, 0.1, 0.25, 4096)), plain(params(0.1, 0.1, 0.25, 4096));
  const std::int64_t start = imax - 3000;
  wrapped.reset({}, start, start);
  plain.reset({}, 0, 0);
  OdometryStep a, b;
  for (std::int64_t k = 1; k <= 10; ++k) {
    const std::int64_t total_r = 700 * k, total_l = 500 * k;
    const auto as_int32 = [](std::int64_t x) {  // what an int32 register reads
      return static_cast<std::int64_t>(static_cast<std::int32_t>(static_cast<std::uint32_t>(x)));
    };
    ASSERT_EQ(wrapped.update(as_int32(start + total_r), as_int32(start + total_l), 0.01, a), Status::kOk);
    ASSERT_EQ(plain.update(total_r, total_l, 0.01, b), Status::kOk);
    EXPECT_EQ(a.dcounts_right, 700);
    EXPECT_EQ(a.dcounts_left, 500);
    EXPECT_EQ(a.pose.x, b.pose.x);
    EXPECT_EQ(a.pose.y, b.pose.y);
    EXPECT_EQ(a.pose.theta, b.pose.theta);
  }
  EXPECT_LT(static_cast<std::int32_t>(static_cast<std::uint32_t>(start + 7000)), 0);  // it wrapped
}

// Forward counts on both wheels: +x; the right wheel faster: +theta (counter-clockwise).
TEST(Odometry, SignsOfTheMotion) {
  const double r = 0.1, R = 0.25;
  const std::int64_t cpr = 1000;
  OdometryStep s;
  Odometry fwd(params(r, r, R, cpr));
  fwd.reset({}, 0, 0);
  ASSERT_EQ(fwd.update(100, 100, 0.1, s), Status::kOk);
  EXPECT_NEAR(s.pose.x, r * kTwoPi * 0.1, 1e-15);  // a tenth of a turn of both wheels
  EXPECT_EQ(s.pose.y, 0.0);
  EXPECT_EQ(s.pose.theta, 0.0);
  EXPECT_NEAR(s.velocity.v, r * kTwoPi * 0.1 / 0.1, 1e-14);
  EXPECT_EQ(s.velocity.w, 0.0);

  Odometry left_turn(params(r, r, R, cpr));
  left_turn.reset({}, 0, 0);
  ASSERT_EQ(left_turn.update(120, 80, 0.1, s), Status::kOk);
  EXPECT_NEAR(s.pose.theta, r * kTwoPi * 0.04 / (2 * R), 1e-15);
  EXPECT_GT(s.pose.theta, 0.0);
  EXPECT_GT(s.velocity.w, 0.0);
  EXPECT_GT(s.pose.x, 0.0);
  EXPECT_GT(s.pose.y, 0.0);  // turning left moves to +y

  Odometry back(params(r, r, R, cpr));
  back.reset({}, 0, 0);
  ASSERT_EQ(back.update(-100, -100, 0.1, s), Status::kOk);
  EXPECT_LT(s.pose.x, 0.0);
  EXPECT_LT(s.velocity.v, 0.0);

  Odometry spin(params(r, r, R, cpr));  // on the spot, clockwise
  spin.reset({}, 0, 0);
  ASSERT_EQ(spin.update(-50, 50, 0.1, s), Status::kOk);
  EXPECT_NEAR(s.pose.theta, -r * kTwoPi * 0.1 / (2 * R), 1e-15);
  EXPECT_NEAR(s.pose.x, 0.0, 1e-18);
}

// A million periods from counts: the heading is r (N_R - N_L) q / (2 R) to a few ulps of it
// (q = 2 pi / 4096; it is not a sum of a million rounded increments), and on a straight line x
// is N ds cos theta to a few ulps (compensated sums: a plain sum of 4.6e-4 m onto 460 m loses
// up to half an ulp, 2.8e-14 m, at every period, 1e-8 m over the run).
TEST(Odometry, AMillionPeriodsFromCountsDoNotDrift) {
  const double r = 0.1, R = 0.25, q = kTwoPi / 4096;
  const int n = 1000000;
  Odometry turn(params(r, r, R, 4096)), line(params(r, r, R, 4096));
  turn.reset({}, 0, 0);
  line.reset({0.0, 0.0, 0.3}, 0, 0);
  OdometryStep s;
  for (std::int64_t k = 1; k <= n; ++k) {
    ASSERT_EQ(turn.update(3 * k, k, 0.001, s), Status::kOk);
    ASSERT_EQ(line.update(3 * k, 3 * k, 0.001, s), Status::kOk);
  }
  const double theta = r * (2.0 * n) * q / (2 * R);  // 613.6 rad
  EXPECT_NEAR(turn.pose().theta, theta, 4 * 1.2e-13);
  const double x = n * (r * 3 * q) * std::cos(0.3);  // 440 m
  EXPECT_NEAR(line.pose().x, x, 1e-11);
  EXPECT_NEAR(line.pose().y, x * std::tan(0.3), 1e-11);
  EXPECT_EQ(line.pose().theta, 0.3);
}

// A period that is not finite and > 0 changes nothing; the next one integrates both periods'
// counts (they are absolute readings). Without counts_per_rev the counts are refused.
TEST(Odometry, ABadPeriodIsRefusedAndNothingIsLost) {
  Odometry odo(params(0.1, 0.1, 0.25, 1000));
  odo.reset({}, 0, 0);
  OdometryStep s;
  for (double dt : {0.0, -0.01, std::numeric_limits<double>::quiet_NaN(),
                    std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(odo.update(100, 100, dt, s), Status::kInvalidMeasurement) << dt;
    EXPECT_EQ(odo.pose().x, 0.0);
  }
  ASSERT_EQ(odo.update(200, 200, 0.02, s), Status::kOk);
  EXPECT_EQ(s.dcounts_right, 200);
  EXPECT_NEAR(s.pose.x, 0.1 * kTwoPi * 0.2, 1e-15);
  Odometry angles_only(params(0.1, 0.1, 0.25, 0));
  EXPECT_EQ(angles_only.update(1, 1, 0.01, s), Status::kInvalidMeasurement);
  ASSERT_EQ(angles_only.update_angles(1.0, 1.0, 0.01, s), Status::kOk);
  EXPECT_NEAR(s.pose.x, 0.1, 1e-15);
}

TEST(Odometry, BadParametersNameTheFieldTheValueAndTheRule) {
  EXPECT_EQ(message_of([] { Odometry o(params(-0.1, 0.1, 0.25, 4096)); }),
            "odometry.wheel_radius_right_m: -0.1: must be finite and > 0");
  EXPECT_EQ(message_of([] { Odometry o(params(0.1, 0.0, 0.25, 4096)); }),
            "odometry.wheel_radius_left_m: 0: must be finite and > 0");
  EXPECT_EQ(message_of([] { Odometry o(params(0.1, 0.1, std::nan(""), 4096)); }),
            "odometry.half_track_m: nan: must be finite and > 0");
  EXPECT_EQ(message_of([] { Odometry o(params(0.1, 0.1, 0.25, -5)); }),
            "odometry.counts_per_rev: -5: must be >= 0 (0 = the encoders give angles: update_angles)");
  EXPECT_EQ(message_of([] { Odometry o(params(0.1, 0.1, 0.25, 4096, 1)); }),
            "odometry.counter_bits: 1: must be between 2 and 64 (the hardware counter's width)");
  EXPECT_EQ(message_of([] { Odometry o(params(0.1, 0.1, 0.25, 4096, 65)); }),
            "odometry.counter_bits: 65: must be between 2 and 64 (the hardware counter's width)");
  EXPECT_EQ(message_of([] { Odometry o(params(0.1, 0.1, 0.25, 4096, 64)); }), "");
}

// Straight along +x with both wheels alike, the x row decouples: after m predictions
// P_xx = m s^2 r^2 / 2 (U = J diag(s^2, s^2) J^T, J's first row (r/2, r/2), G's first row
// (1, 0), F's first row (1, 0, -dy = 0)), s^2 = q_sd^2 + (rel dphi)^2. A fix z_x taken then
// moves x by K (z_x - x_m), K = P_xx / (P_xx + rm_x), and the later straight predictions carry
// that shift unchanged; P_xx becomes P_xx rm_x / (P_xx + rm_x) + n s^2 r^2 / 2.
TEST(PoseFilter, ALateFixOnAStraightLineMatchesTheScalarKalmanGain) {
  const double r = 0.1, R = 0.25, dphi = 0.2, q_sd = 1e-3, rel = 0.02;
  PoseFilter f;
  ASSERT_TRUE(f.set_geometry(r, r, R, q_sd, rel));
  ASSERT_TRUE(f.reset({0.5, 0.0, 0.0}, 20));
  const int m = 30, n = 7;
  for (int i = 0; i < m + n; ++i) f.predict(dphi, dphi);
  const double s2 = q_sd * q_sd + rel * dphi * rel * dphi;
  const double pxx_m = m * s2 * r * r / 2;
  const double x_m = 0.5 + m * r * dphi;
  const double z_x = x_m + 0.004, rm_x = 1e-6;
  EXPECT_NEAR(f.covariance()(0, 0), (m + n) * s2 * r * r / 2, 1e-18);
  const Mat3 rm = Vec3(rm_x, 1e-6, 1e-6).asDiagonal();
  ASSERT_TRUE(f.correct(n, {z_x, 0.0, 0.0}, rm));
  const double k = pxx_m / (pxx_m + rm_x);
  EXPECT_NEAR(f.pose().x, 0.5 + (m + n) * r * dphi + k * (z_x - x_m), 1e-12);
  EXPECT_NEAR(f.pose().y, 0.0, 1e-15);
  EXPECT_NEAR(f.pose().theta, 0.0, 1e-15);
  EXPECT_NEAR(f.covariance()(0, 0), pxx_m * rm_x / (pxx_m + rm_x) + n * s2 * r * r / 2, 1e-16);
}

// Without process noise the filter's mean is the odometry of the same increments exactly.
TEST(PoseFilter, WithoutNoiseThePredictionIsTheOdometry) {
  PoseFilter f;
  ASSERT_TRUE(f.set_geometry(0.1, 0.098, 0.25, 0.0, 0.0));
  ASSERT_TRUE(f.reset({1.0, 2.0, -0.3}, 8));
  Odometry odo(params(0.1, 0.098, 0.25, 0));
  odo.reset({1.0, 2.0, -0.3});
  OdometryStep s;
  for (int i = 0; i < 500; ++i) {
    const double dr = 0.05 + 0.01 * std::sin(0.1 * i), dl = 0.03;
    f.predict(dr, dl);
    ASSERT_EQ(odo.update_angles(dr, dl, 0.01, s), Status::kOk);
  }
  EXPECT_EQ(f.pose().x, odo.pose().x);
  EXPECT_EQ(f.pose().y, odo.pose().y);
  EXPECT_EQ(f.pose().theta, odo.pose().theta);
  EXPECT_EQ(f.covariance().cwiseAbs().maxCoeff(), 0.0);
}

// The ring keeps `history` estimates: a fix history - 1 predictions old is applied, one
// `history` old is refused and changes nothing; 64 entries at most.
TEST(PoseFilter, TheRingKeepsHistoryEstimatesAndRefusesOlderFixes) {
  PoseFilter f;
  ASSERT_TRUE(f.set_geometry(0.1, 0.1, 0.25, 1e-3, 0.01));
  ASSERT_TRUE(f.reset({}, PoseFilter::kMaxHistory));
  for (int i = 0; i < 100; ++i) f.predict(0.1, 0.1);
  const Mat3 rm = Vec3(1e-6, 1e-6, 1e-6).asDiagonal();
  const Pose before = f.pose();
  EXPECT_FALSE(f.correct(64, {0.0, 0.0, 0.0}, rm));
  EXPECT_EQ(f.pose().x, before.x);
  EXPECT_TRUE(f.correct(63, {before.x - 0.63, 0.0, 0.0}, rm));  // where it was then
  ASSERT_TRUE(f.reset({}, 3));
  f.predict(0.1, 0.1);
  EXPECT_FALSE(f.correct(2, {}, rm));  // only 2 estimates yet (the initial one and this)
  EXPECT_TRUE(f.correct(1, {}, rm));
}

TEST(PoseFilter, BadParametersNameTheFieldTheValueAndTheRule) {
  PoseFilter f;
  ASSERT_TRUE(f.reset({}, 10));
  EXPECT_EQ(message_of([&] { f.reset({}, 65); }),
            "pose_filter.history: 65: must be between 1 and 64 (the filter's ring; the fix "
            "latency in periods, plus 2)");
  EXPECT_EQ(message_of([&] { f.reset({}, 0); }),
            "pose_filter.history: 0: must be between 1 and 64 (the filter's ring; the fix "
            "latency in periods, plus 2)");
  EXPECT_EQ(f.history(), 10u);  // left as it was
  EXPECT_EQ(message_of([&] { f.reset({std::nan(""), 0.0, 1.5}, 10); }),
            "pose_filter.initial_pose: [nan, 0, 1.5]: must be finite");
  BasicPoseFilter<8> small;
  EXPECT_EQ(message_of([&] { small.reset({}, 9); }),
            "pose_filter.history: 9: must be between 1 and 8 (the filter's ring; the fix latency "
            "in periods, plus 2)");
  EXPECT_EQ(message_of([&] { f.set_geometry(0.1, 0.1, 0.0, 0.0, 0.0); }),
            "pose_filter.half_track_m: 0: must be finite and > 0");
  EXPECT_EQ(message_of([&] { f.set_geometry(-0.1, 0.1, 0.25, 0.0, 0.0); }),
            "pose_filter.wheel_radius_right_m: -0.1: must be finite and > 0");
  EXPECT_EQ(message_of([&] { f.set_geometry(0.1, 0.1, 0.25, -1e-3, 0.0); }),
            "pose_filter.quantisation_sd_rad: -0.001: must be finite and >= 0");
  EXPECT_EQ(message_of([&] {
              f.set_geometry(0.1, 0.1, 0.25, 0.0, std::numeric_limits<double>::infinity());
            }),
            "pose_filter.wheel_increment_relative_sd: inf: must be finite and >= 0");
}
