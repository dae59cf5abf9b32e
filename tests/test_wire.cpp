// The controller's wire format (nhtrack/control/wire.hpp): the CRC against its published
// check value, frames through the decoder (garbage before, a flipped bit), the measurement and
// command payloads (version 5 on: encoder counts and a fix in, the estimator's ticks out), and the
// parameters: a controller rebuilt from encode_params/decode_params commands the same torques,
// to the last bit, as the one it was encoded from; the robot side (odometry, filter) against
// closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <tuple>
#include <type_traits>
#include <vector>

#include "nhtrack/control/wire.hpp"
#include "nhtrack/sim/plant.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

std::vector<std::uint8_t> frame(std::uint8_t type, const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> out(payload.size() + wire::kFrameOverhead);
  out.resize(wire::encode_frame(type, payload.data(), payload.size(), out.data()));
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

// CRC-16/CCITT-FALSE's check value (the CRC of the ASCII digits 1 to 9) is 0x29B1, as the
// catalogue of parametrised CRCs lists it
TEST(Wire, CrcMatchesItsPublishedCheckValue) {
  const char* digits = "123456789";
  EXPECT_EQ(wire::crc16(reinterpret_cast<const std::uint8_t*>(digits), 9), 0x29B1);
  EXPECT_EQ(wire::crc16(nullptr, 0), 0xFFFF);
}

TEST(Wire, FramesPassTheDecoderAndABrokenOneIsCaught) {
  const std::vector<std::uint8_t> payload = {1, 2, 3, 0xA5, 0x5A, 255};
  std::vector<std::uint8_t> bytes = {0x00, 0xA5, 0x17, 0x5A};  // garbage, a false start
  const auto f = frame(wire::kCommand, payload);
  ASSERT_EQ(f.size(), payload.size() + 7);
  EXPECT_EQ(f[0], 0xA5);
  EXPECT_EQ(f[1], 0x5A);
  EXPECT_EQ(f[2], 'C');
  EXPECT_EQ(f[3], payload.size());
  EXPECT_EQ(f[4], 0);
  bytes.insert(bytes.end(), f.begin(), f.end());
  wire::FrameDecoder d;
  int frames = 0;
  for (std::uint8_t b : bytes) {
    const auto r = d.feed(b);
    ASSERT_NE(r, wire::FrameDecoder::kBadCrc);
    if (r == wire::FrameDecoder::kFrame) {
      ++frames;
      EXPECT_EQ(d.type(), wire::kCommand);
      ASSERT_EQ(d.size(), payload.size());
      EXPECT_EQ(std::vector<std::uint8_t>(d.payload(), d.payload() + d.size()), payload);
    }
  }
  EXPECT_EQ(frames, 1);
  // every single-bit flip in the type, length, payload or CRC is detected (or, in the length,
  // leaves the frame incomplete)
  for (std::size_t i = 2; i < f.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      auto g = f;
      g[i] ^= static_cast<std::uint8_t>(1 << bit);
      wire::FrameDecoder e;
      bool accepted = false;
      for (std::uint8_t b : g) accepted |= e.feed(b) == wire::FrameDecoder::kFrame;
      EXPECT_FALSE(accepted) << "byte " << i << " bit " << bit;
    }
  // an empty payload, and one too long
  wire::FrameDecoder e;
  wire::FrameDecoder::Result last = wire::FrameDecoder::kNeedMore;
  for (std::uint8_t b : frame(wire::kEnd, {})) last = e.feed(b);
  EXPECT_EQ(last, wire::FrameDecoder::kFrame);
  EXPECT_EQ(e.size(), 0u);
  std::uint8_t big[wire::kMaxPayload + 1 + wire::kFrameOverhead];
  EXPECT_EQ(wire::encode_frame(wire::kParams, big, wire::kMaxPayload + 1, big), 0u);
  const std::uint8_t too_long[] = {0xA5, 0x5A, 'P', 0x01, 0x08};  // n = 2049
  wire::FrameDecoder h;
  for (std::uint8_t b : too_long) last = h.feed(b);
  EXPECT_EQ(last, wire::FrameDecoder::kTooLong);
}

TEST(Wire, MeasurementAndCommandRoundTrip) {
  // version 5's 'M' frame: t_s (8), two counters (4 + 4), the fix's flag and age (1 + 1) and
  // pose (3 x 4), the reference sample (7 x 4 + 1 + 2 x 4); version 4's was 65 bytes
  static_assert(wire::kParamsVersion == 6);  // 6: the params frame gained estimator.torque_lag_s
  EXPECT_EQ(wire::kMeasurementBytes, 8u + 8u + 2u + 12u + 28u + 1u + 8u);
  EXPECT_EQ(wire::kCommandBytes, 1u + 8u + 1u + 12u + 32u + 4u * 4u);
  wire::MeasurementFrame m;
  m.t_s = 3600.000123456789;  // binary64 on the wire: a float would lose the microseconds
  m.counts_right = 0xFFFFFFFFu;
  m.counts_left = 0x80000000u;
  m.has_fix = true;
  m.fix_steps_ago = 200;
  m.fix = {1.25, -2.5, 7.0};
  m.ref = {1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, true, 0.6, 0.8};
  std::uint8_t buf[wire::kMeasurementBytes];
  wire::encode_measurement(m, buf);
  EXPECT_EQ(buf[8], 0xFF);   // little-endian counts
  EXPECT_EQ(buf[15], 0x80);
  wire::MeasurementFrame back;
  ASSERT_TRUE(wire::decode_measurement(buf, sizeof buf, back));
  EXPECT_TRUE(same_bits(back.t_s, m.t_s));
  EXPECT_EQ(back.counts_right, 0xFFFFFFFFu);
  EXPECT_EQ(back.counts_left, 0x80000000u);
  EXPECT_TRUE(back.has_fix);
  EXPECT_EQ(back.fix_steps_ago, 200);
  EXPECT_EQ(back.fix.y, -2.5);
  EXPECT_EQ(back.fix.theta, 7.0);
  EXPECT_EQ(back.ref.w_dot, 7.0);
  EXPECT_TRUE(back.ref.has_trig);
  EXPECT_EQ(back.ref.cos_theta, static_cast<double>(0.8f));  // binary32 on the wire
  EXPECT_FALSE(wire::decode_measurement(buf, sizeof buf - 1, back));
  EXPECT_FALSE(wire::decode_measurement(buf, 65, back));  // a version 4 frame
  buf[16] = 2;                                            // a fix flag that is not 0 or 1
  EXPECT_FALSE(wire::decode_measurement(buf, sizeof buf, back));

  wire::CommandFrame c;
  c.status = 3;
  c.right_n_m = -1.5f;
  c.left_n_m = 2.25f;
  c.saturated = 1;
  c.theta_hat[1] = 5.0f;
  c.update_ticks = 123456;
  c.estimator_ticks = 654;
  c.allocated_bytes = 7;
  c.stack_bytes = 4096;
  std::uint8_t cb[wire::kCommandBytes];
  wire::encode_command(c, cb);
  wire::CommandFrame d;
  ASSERT_TRUE(wire::decode_command(cb, sizeof cb, d));
  EXPECT_EQ(d.status, 3);
  EXPECT_EQ(d.right_n_m, -1.5f);
  EXPECT_EQ(d.left_n_m, 2.25f);
  EXPECT_EQ(d.saturated, 1);
  EXPECT_EQ(d.theta_hat[1], 5.0f);
  EXPECT_EQ(d.update_ticks, 123456u);
  EXPECT_EQ(d.estimator_ticks, 654u);
  EXPECT_EQ(d.allocated_bytes, 7u);
  EXPECT_EQ(d.stack_bytes, 4096u);
  EXPECT_FALSE(wire::decode_command(cb, sizeof cb - 1, d));
}

// The parameters of every velocity law and of the field options survive the wire: the
// rebuilt controller commands the same torques, bit for bit, over a closed loop.
// field_circle also with the composite and least-squares estimators (params version 2), and
// with the torque lag modelled and gamma derived (version 6).
TEST(Wire, RebuiltControllerCommandsTheSameTorques) {
  struct Case {
    const char* name;
    EstimatorType estimator;
    double torque_lag_s;
  };
  const Case cases[] = {{"circle", EstimatorType::kGradient, 0.0},
                        {"field_circle", EstimatorType::kGradient, 0.0},
                        {"park_slot", EstimatorType::kGradient, 0.0},
                        {"parallel", EstimatorType::kGradient, 0.0},
                        {"garage", EstimatorType::kGradient, 0.0},
                        {"field_circle", EstimatorType::kComposite, 0.0},
                        {"field_circle", EstimatorType::kLeastSquares, 0.0},
                        {"field_circle", EstimatorType::kLeastSquares, 0.015}};
  for (const auto& [name, estimator, lag] : cases) {
    SCOPED_TRACE(std::string(name) + " " + to_string(estimator) + " lag " + std::to_string(lag));
    Scenario sc = test::builtin(name);
    sc.torque_controller.estimator.type = estimator;
    if (lag > 0.0) {
      sc.torque_controller.estimator.torque_lag_s = lag;
      sc.torque_controller.gamma_auto = true;
    }
    if (sc.control.rate_hz == 0.0) sc.control.rate_hz = 100.0;
    sc.duration_s = std::min(sc.duration_s, 20.0);
    SampledPlant plant(sc);
    Controller ctl(sc, plant.torque_limit_n_m());
    std::vector<double> v(wire::kMaxParamValues);
    const int n = wire::encode_params(ctl.params(), ctl.state(), v.data());
    ASSERT_GT(n, 0);
    wire::ParamsSpec spec;
    const char* why = nullptr;
    ASSERT_TRUE(wire::decode_params(v.data(), n, spec, why)) << why;
    Controller copy(wire::make_controller_params(spec), wire::initial_state_of(spec));
    ControllerOutput a, b;
    std::string err;
    while (true) {
      const Measurement& m = plant.measurement();
      const ControllerMeasurement cm{plant.time_s(), m.pose, m.x2};
      ASSERT_EQ(ctl.update(cm, a), Status::kOk);
      ASSERT_EQ(copy.update(cm, a.ref, b), Status::kOk);
      ASSERT_TRUE(same_bits(a.wheels.right_n_m, b.wheels.right_n_m) &&
                  same_bits(a.wheels.left_n_m, b.wheels.left_n_m))
          << "t = " << plant.time_s() << " s: " << a.wheels.right_n_m << " against " << b.wheels.right_n_m;
      if (plant.step_index() == plant.steps_total()) break;
      ASSERT_EQ(plant.step(a.wheels, err), Status::kOk) << err;
    }
  }
}

TEST(Wire, BrokenParameterFramesAreRefusedWithAReason) {
  Scenario sc = test::builtin("circle");
  sc.control.rate_hz = 100.0;
  Controller ctl(sc);
  std::vector<double> v(wire::kMaxParamValues);
  const int n = wire::encode_params(ctl.params(), ctl.state(), v.data());
  wire::ParamsSpec spec;
  const char* why = nullptr;
  EXPECT_FALSE(wire::decode_params(v.data(), n - 1, spec, why));
  EXPECT_STREQ(why, "params: the frame ends early");
  v[n] = 0.0;
  EXPECT_FALSE(wire::decode_params(v.data(), n + 1, spec, why));
  EXPECT_STREQ(why, "params: the frame is longer than this version's layout");
  auto w = v;
  w[0] = wire::kParamsVersion + 1;
  EXPECT_FALSE(wire::decode_params(w.data(), n, spec, why));
  EXPECT_STREQ(why, "params: not this version's layout");
  w = v;
  w[0] = 4;  // the layout before the robot side
  EXPECT_FALSE(wire::decode_params(w.data(), n, spec, why));
  EXPECT_STREQ(why, "params: not this version's layout");
  w = v;
  w[1] = 7;  // the velocity law
  EXPECT_FALSE(wire::decode_params(w.data(), n, spec, why));
  EXPECT_STREQ(why, "params: unknown velocity law");
  w = v;
  w[1] = 0.5;
  EXPECT_FALSE(wire::decode_params(w.data(), n, spec, why));
  EXPECT_STREQ(why, "params: a count or choice is not an integer");
  // a value the controller's checks refuse: decoded, then refused by its constructor with the
  // host's own message
  w = v;
  w[3] = -4.0;  // the paper law's k0_per_s
  ASSERT_TRUE(wire::decode_params(w.data(), n, spec, why)) << why;
  EXPECT_EQ(spec.paper.k0_per_s, -4.0);
  try {
    Controller bad(wire::make_controller_params(spec), wire::initial_state_of(spec));
    FAIL() << "accepted k0 < 0";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "velocity_controller.k0_per_s: -4: must be finite and > 0");
  }
}

// The robot side travels in the 'P' frame's last 16 values (wire::kRobotSideValues), each
// rounded once.
TEST(Wire, RobotSideSurvivesTheParameterFrame) {
  Scenario sc = test::builtin("circle");
  sc.control.rate_hz = 100.0;
  Controller ctl(sc);
  wire::RobotSideSpec side;
  side.counts_per_rev = 2048;
  side.counter_bits = 16;
  side.wheel_radius_right_m = 0.101;
  side.wheel_radius_left_m = 0.099;
  side.half_track_m = 0.26;
  side.initial_pose = {1.0, -2.0, 0.5};
  side.initial_velocity = {0.25, -0.125};
  side.fused = true;
  side.quantisation_sd_rad = 1e-3;
  side.wheel_increment_relative_sd = 0.01;
  side.history = 7;
  side.fix_position_sd_m = 0.001;
  side.fix_heading_sd_rad = 0.0035;
  std::vector<double> v(wire::kMaxParamValues), v0(wire::kMaxParamValues);
  const int n = wire::encode_params(ctl.params(), ctl.state(), v.data(), side);
  EXPECT_EQ(n, wire::encode_params(ctl.params(), ctl.state(), v0.data()));
  EXPECT_EQ(v[n - wire::kRobotSideValues], 2048.0);  // the robot side's first value
  EXPECT_EQ(v[n - 1], 0.0035);
  wire::ParamsSpec spec;
  const char* why = nullptr;
  ASSERT_TRUE(wire::decode_params(v.data(), n, spec, why)) << why;
  const wire::RobotSideSpec& b = spec.robot_side;
  EXPECT_EQ(b.counts_per_rev, 2048);
  EXPECT_EQ(b.counter_bits, 16);
  EXPECT_EQ(b.wheel_radius_left_m, 0.099);
  EXPECT_EQ(b.initial_pose.theta, 0.5);
  EXPECT_EQ(b.initial_velocity.w, -0.125);
  EXPECT_TRUE(b.fused);
  EXPECT_EQ(b.history, 7);
  EXPECT_EQ(b.fix_heading_sd_rad, 0.0035);
  // robot-side values their checks refuse (the filter's quantisation sd, the side's value 11;
  // the odometry's counts per revolution, value 0): decoded, then refused by set_up with the
  // host's message, which the board sends for the same value (tests/mcu_test.sh,
  // --robot-param-value 11=-0.25 and 0=-4096)
  std::vector<double> w = v;
  w[n - wire::kRobotSideValues + 11] = -0.25;
  ASSERT_TRUE(wire::decode_params(w.data(), n, spec, why)) << why;
  EXPECT_EQ(spec.robot_side.quantisation_sd_rad, -0.25);
  wire::RobotSide rs;
  try {
    rs.set_up(spec.robot_side);
    FAIL() << "accepted quantisation_sd_rad = -0.25";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "pose_filter.quantisation_sd_rad: -0.25: must be finite and >= 0");
  }
  w = v;
  w[n - wire::kRobotSideValues] = -4096;  // the odometry's counts_per_rev (--robot-param-value 0=-4096)
  ASSERT_TRUE(wire::decode_params(w.data(), n, spec, why)) << why;
  try {
    rs.set_up(spec.robot_side);
    FAIL() << "accepted counts_per_rev = -4096";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "odometry.counts_per_rev: -4096: must be >= 0 (0 = the encoders give angles: update_angles)");
  }
  // the fixes' standard deviations (values 14, 15), which the side squares: a negative one
  // would pass as its square, a NaN would poison every correction
  // and counts_per_rev 0, the odometry's angle mode, which the side's frames (counts) cannot feed
  const std::tuple<int, double, const char*> side_cases[] = {
      {14, -0.001, "pose_filter.fix_position_sd_m: -0.001: must be finite and >= 0"},
      {15, std::nan(""), "pose_filter.fix_heading_sd_rad: nan: must be finite and >= 0"},
      {0, 0.0,
       "odometry.counts_per_rev: 0: must be > 0 on the robot side (its measurement frames carry the encoders' "
       "counts)"}};
  for (const auto& [index, value, want] : side_cases) {
    w = v;
    w[n - wire::kRobotSideValues + index] = value;
    ASSERT_TRUE(wire::decode_params(w.data(), n, spec, why)) << why;
    EXPECT_EQ(test::invalid_input_of([&] { rs.set_up(spec.robot_side); }), want);
  }
}

// The device's measurement (wire::RobotSide) against closed forms: r = 0.1 m, R = 0.25 m, 4096
// counts per revolution; 1024 counts on both wheels are a straight line of r pi / 2, the right
// counter wrapping on the way; the fused pose with a fix of the prediction's variance is half
// way to the fix.
TEST(Wire, RobotSideMeasuresFromCountsAndFixes) {
  const double r = 0.1, pi = 3.14159265358979323846;
  wire::RobotSideSpec side;
  side.initial_pose = {1.0, 2.0, 0.5};
  side.initial_velocity = {0.3, 0.1};
  wire::RobotSide rs;
  ASSERT_TRUE(rs.set_up(side));
  wire::MeasurementFrame f;
  ControllerMeasurement m;
  f.counts_right = 0xFFFFFF00u;  // 256 counts before the wrap
  f.counts_left = 5;
  ASSERT_EQ(rs.measure(f, m), Status::kOk);  // the first frame: the initial pose and velocity
  EXPECT_EQ(m.t_s, 0.0);
  EXPECT_EQ(m.pose.x, 1.0);
  EXPECT_EQ(m.pose.theta, 0.5);
  EXPECT_EQ(m.velocity.v, 0.3);
  EXPECT_EQ(m.velocity.w, 0.1);
  f.t_s = 0.01;
  f.counts_right += 1024u;  // wraps to 768
  f.counts_left += 1024u;
  ASSERT_EQ(f.counts_right, 768u);
  ASSERT_EQ(rs.measure(f, m), Status::kOk);
  EXPECT_NEAR(m.pose.x, 1.0 + r * pi / 2 * std::cos(0.5), 1e-14);
  EXPECT_NEAR(m.pose.y, 2.0 + r * pi / 2 * std::sin(0.5), 1e-14);
  EXPECT_EQ(m.pose.theta, 0.5);
  EXPECT_NEAR(m.velocity.v, r * pi / 2 / 0.01, 1e-12);
  EXPECT_EQ(m.velocity.w, 0.0);
  const ControllerMeasurement kept = m;
  EXPECT_EQ(rs.measure(f, m), Status::kInvalidMeasurement);  // the same t_s: no period
  EXPECT_EQ(m.pose.x, kept.pose.x);

  // fused: one straight step of pi/2 on both wheels, quantisation sd s = 0.01 rad, no relative
  // noise: P_xx = r^2 s^2 / 2 (U = J diag(s^2, s^2) J^T, G's first row (1, 0) at theta 0);
  // a fix 2 mm ahead with sd_x^2 = P_xx (and the 1e-12 floor) has the gain 1/2 on x
  wire::RobotSideSpec fs;
  fs.fused = true;
  fs.quantisation_sd_rad = 0.01;
  fs.wheel_increment_relative_sd = 0.0;
  fs.history = 3;
  fs.fix_position_sd_m = std::sqrt(r * r * 0.01 * 0.01 / 2);
  fs.fix_heading_sd_rad = 0.01;
  wire::RobotSide fused;
  ASSERT_TRUE(fused.set_up(fs));
  wire::MeasurementFrame g;
  g.has_fix = true;  // at t = 0 on P = 0: no gain, the known pose stays
  g.fix = {0.5, 0.5, 0.5};
  ASSERT_EQ(fused.measure(g, m), Status::kOk);
  EXPECT_EQ(m.pose.x, 0.0);
  EXPECT_EQ(m.pose.theta, 0.0);
  g.t_s = 0.01;
  g.counts_right = g.counts_left = 1024;
  g.fix = {r * pi / 2 + 0.002, 0.0, 0.0};
  ASSERT_EQ(fused.measure(g, m), Status::kOk);
  EXPECT_NEAR(m.pose.x, r * pi / 2 + 0.001, 1e-8);
  EXPECT_NEAR(m.pose.y, 0.0, 1e-15);
  EXPECT_NEAR(m.velocity.v, r * pi / 2 / 0.01, 1e-12);  // the odometry's, not the fix's

  // a refused robot side: the check's message (the device sends it in its 'A' frame)
  wire::RobotSideSpec bad;
  bad.counter_bits = 70;
  wire::RobotSide b;
  try {
    b.set_up(bad);
    FAIL() << "accepted counter_bits = 70";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "odometry.counter_bits: 70: must be between 2 and 64 (the hardware counter's width)");
  }
  bad = {};
  bad.fused = true;
  bad.history = 0;
  try {
    b.set_up(bad);
    FAIL() << "accepted history = 0";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "pose_filter.history: 0: must be between 1 and 64 (the filter's ring; the fix latency in "
                 "periods, plus 2)");
  }
  EXPECT_EQ(b.measure(f, m), Status::kInvalidMeasurement);  // not set up
}

// No virtual call in Controller::update: nothing it holds or calls through is polymorphic (the
// firmware's disassembly is checked for indirect calls too: mcu/check_calls.py, ctest
// mcu_firmware_builds_without_heap_or_unwinding)
static_assert(!std::is_polymorphic_v<Controller>);
static_assert(!std::is_polymorphic_v<AdaptiveTorqueController>);
static_assert(!std::is_polymorphic_v<PaperVelocityController>);
static_assert(!std::is_polymorphic_v<KanayamaVelocityController>);
static_assert(!std::is_polymorphic_v<PolarVelocityController>);
static_assert(!std::is_polymorphic_v<HandoverVelocityController>);
static_assert(!std::is_polymorphic_v<detail::HoldMap>);
static_assert(!std::is_polymorphic_v<Reference>);
