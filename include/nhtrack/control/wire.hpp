// The controller's wire format: how a host talks to an nhtrack::Controller that runs elsewhere
// (a microcontroller over a UART, or another process over a pipe), one framed message per
// period, in lockstep. The processor-in-the-loop test (mcu/, docs/deploy.md) uses it; so can a
// robot whose controller board is fed by a host.
//
// A frame is
//   0xA5 0x5A | type (1 byte) | n (2 bytes, little-endian) | payload (n bytes) | crc (2 bytes, LE)
// with crc = CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF, no reflection, no final
// xor) over type, n and the payload. Numbers are little-endian IEEE 754 (every supported target,
// x86-64 and Arm Cortex-M, is little-endian: checked at compile time).
//
// The exchange:
//   host -> device  'P' params: the ControllerParams, the initial estimates and the robot side
//                   (RobotSideSpec: the odometry's and filter's parameters, the initial pose
//                   and velocity), as binary64 values (encode_params; about 150 values)
//   device -> host  'A' ack: status byte (0 = accepted) and, when refused, the parameter
//                   check's message (the same text as the InvalidInput of a host build)
//   host -> device  'M' measurement: t_s (binary64), the raw readings of the two wheel
//                   encoders' counters (uint32 each, right then left: the counter's value
//                   modulo 2^32, wrapping), a localisation fix (a byte: 0 none, 1 one; a byte:
//                   the periods since it was taken; binary32 x, y, theta) and the reference
//                   sample (binary32 x, y, theta, v, w, v_dot, w_dot, has_trig as 0/1,
//                   sin theta_r, cos theta_r). The device turns the counts into the
//                   measurement with nhtrack::Odometry (and nhtrack::PoseFilter when the 'P'
//                   frame asks for the fused pose) before Controller::update: see RobotSide.
//   device -> host  'C' command: status, the wheel torques (right, left) [N m], saturated, the
//                   believed error (x_e, y_e, theta_e), theta_hat (4), tau_m_hat (4), and the
//                   counters of the device: timer ticks spent in update(), timer ticks spent
//                   in the odometry and the filter before it, bytes allocated
//                   since set-up (0 when update allocates nothing) and the deepest stack use
//                   since reset [bytes] (0 when the board does not measure it)
//   host -> device  'E' end: the device stops (the emulated one exits)
// Measurements (but for the integer counts) and commands are binary32 whatever the device's
// scalar: a float device and a double one read the same inputs.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>

#include "nhtrack/control/odometry.hpp"
#include "nhtrack/control/pose_filter.hpp"
#include "nhtrack/controller.hpp"

namespace nhtrack::wire {

static_assert(std::endian::native == std::endian::little, "the wire format is little-endian");

constexpr std::uint8_t kSync0 = 0xA5, kSync1 = 0x5A;
constexpr std::size_t kMaxPayload = 2048;
constexpr std::size_t kFrameOverhead = 7;  // sync (2), type, n (2), crc (2)

enum FrameType : std::uint8_t {
  kParams = 'P',
  kAck = 'A',
  kMeasurement = 'M',
  kCommand = 'C',
  kEnd = 'E',
};

// CRC-16/CCITT-FALSE of n bytes, continuing from crc (its check value, of "123456789", is 0x29B1)
std::uint16_t crc16(const std::uint8_t* data, std::size_t n, std::uint16_t crc = 0xFFFF);

// Writes the frame into out (room for n + kFrameOverhead bytes); returns its length, 0 when n
// exceeds kMaxPayload.
std::size_t encode_frame(std::uint8_t type, const std::uint8_t* payload, std::size_t n,
                         std::uint8_t* out);

// Reads frames one byte at a time (a UART's receive register); bytes before a sync pair are
// skipped, so a reader that starts mid-stream finds the next frame.
class FrameDecoder {
 public:
  enum Result { kNeedMore, kFrame, kBadCrc, kTooLong };
  Result feed(std::uint8_t b);
  std::uint8_t type() const { return type_; }
  const std::uint8_t* payload() const { return buf_; }
  std::size_t size() const { return n_; }

 private:
  int stage_ = 0;  // 0, 1: sync; 2: type; 3, 4: n; 5: payload; 6, 7: crc
  std::uint8_t type_ = 0;
  std::size_t n_ = 0, got_ = 0;
  std::uint16_t crc_ = 0;
  std::uint8_t buf_[kMaxPayload] = {};
};

// What a 'M' frame carries (wire version 5; version 4's carried the pose and velocity, 65 bytes).
struct MeasurementFrame {
  double t_s = 0.0;
  std::uint32_t counts_right = 0, counts_left = 0;  // the counters' raw readings [counts]
  bool has_fix = false;
  std::uint8_t fix_steps_ago = 0;  // the fix was taken this many periods ago (0 = now)
  Pose fix;
  ReferenceSample ref;
};
constexpr std::size_t kMeasurementBytes = 8 + 4 * 2 + 1 + 1 + 4 * 3 + 4 * 7 + 1 + 4 * 2;
void encode_measurement(const MeasurementFrame& f, std::uint8_t* out);  // kMeasurementBytes
bool decode_measurement(const std::uint8_t* in, std::size_t n, MeasurementFrame& f);

// What a 'C' frame carries.
struct CommandFrame {
  std::uint8_t status = 0;  // Status as its value
  float right_n_m = 0.0f, left_n_m = 0.0f;
  std::uint8_t saturated = 0;
  float x_e_m = 0.0f, y_e_m = 0.0f, theta_e_rad = 0.0f;
  float theta_hat[4] = {}, tau_m_hat[4] = {};
  std::uint32_t update_ticks = 0;     // the device's timer ticks in update()
  std::uint32_t estimator_ticks = 0;  // in the odometry and the filter (the measurement)
  std::uint32_t allocated_bytes = 0;  // since set-up
  std::uint32_t stack_bytes = 0;      // the stack's high-water mark since reset (0: not measured)
};
constexpr std::size_t kCommandBytes = 1 + 8 + 1 + 12 + 32 + 16;
void encode_command(const CommandFrame& c, std::uint8_t* out);  // kCommandBytes
bool decode_command(const std::uint8_t* in, std::size_t n, CommandFrame& c);
// the command frame of one update's output (counters 0)
CommandFrame command_of(Status s, const ControllerOutput& out);

// The parameters and initial estimates as binary64 values: up to kMaxParamValues, returns the
// count (the layout is versioned by its first value, kParamsVersion).
constexpr int kMaxParamValues = 200;
// 2: torque_controller.estimator (7 values after robust); 3: its identification window,
// min_excitation and hold_unexcited (3 values after those); 4: torque_controller.com_offset_m
// (1 value after them); 5: the robot side (RobotSideSpec, 16 values at the end) and the 'M'
// frame of encoder counts and fixes; 6: torque_controller.estimator.torque_lag_s (1 value
// after com_offset_m)
constexpr int kParamsVersion = 6;

// The robot side of the device: what turns the 'M' frame's counts and fixes into the
// controller's measurement (control/odometry.hpp, pose_filter.hpp). Its fields are the 'P'
// frame's last kRobotSideValues values, in this order (initial_pose as x, y, theta;
// initial_velocity as v, w).
struct RobotSideSpec {
  std::int64_t counts_per_rev = 4096;  // OdometryParams
  int counter_bits = 32;               // the wire's counters are 32-bit
  real wheel_radius_right_m = 0.1, wheel_radius_left_m = 0.1, half_track_m = 0.25;  // assumed
  Pose initial_pose;          // the pose at the first 'M' frame's counts
  Velocity initial_velocity;  // the velocity the first measurement reads (no period before it)
  bool fused = false;         // the pose: the filter's (true) or the odometry's
  real quantisation_sd_rad = 0.0, wheel_increment_relative_sd = 0.0;  // PoseFilterCore::set_geometry
  int history = 3;            // BasicPoseFilter::reset (1 to PoseFilter::kMaxHistory)
  // the fixes' standard deviations [m, rad]: the correction's covariance diag(sp^2, sp^2,
  // sh^2) + 1e-12 I (a floor that keeps an exact fix's innovation non-singular)
  real fix_position_sd_m = 0.0, fix_heading_sd_rad = 0.0;
};
constexpr int kRobotSideValues = 16;

int encode_params(const ControllerParams& p, const ControllerState& initial, double* out,
                  const RobotSideSpec& side = {});

// The device's side: the parameters back, in the device's scalar (each value rounded once
// from binary64). The controllers are constructed (and their parameters checked) by
// make_controller_params; false when the layout is not this version's or a value is out of
// its type's range (then `why` says which).
struct ParamsSpec {
  int velocity_law = 0;  // 0 paper, 1 Kanayama, 2 polar, 3 hand-over
  int primary_law = 0;   // the hand-over's primary: 0 paper, 1 Kanayama
  PaperControllerParams paper;
  KanayamaControllerParams kanayama;
  PolarControllerParams polar;
  real handover_start_s = 0.0, handover_blend_s = 1.0;
  AdaptiveTorqueParams torque;
  RobotParams geometry;
  real wheel_torque_limit_n_m = 0.0;
  bool freeze_adaptation_when_saturated = true;
  real torque_resolution_n_m = 0.0;
  EstimatorUpdate estimator_update = EstimatorUpdate::kExactHold;
  real rate_hz = 100.0;
  real regressor_velocity_time_constant_s = 0.0;
  Vec4 theta_hat0 = Vec4::Zero(), tau_m_hat0 = Vec4::Zero();
  RobotSideSpec robot_side;
};
bool decode_params(const double* v, int n, ParamsSpec& spec, const char*& why);
// The controllers of a spec (their constructors check the parameters: InvalidInput, or
// without exceptions an ErrorCapture's message and an invalid AdaptiveTorqueController).
ControllerParams make_controller_params(const ParamsSpec& spec);
ControllerState initial_state_of(const ParamsSpec& spec);

// The measurement of each 'M' frame, on the device (no heap, nothing thrown): the odometry of
// the counts, the filter's prediction with its increments and its correction with the fix.
// The first frame after set_up gives the initial pose (corrected by its fix when fused) and
// the initial velocity, and starts the counters there; every later one the odometry's step
// over t_s minus the last frame's. The host's own model of the same (Sensors, in double) is
// the comparison.
class RobotSide {
 public:
  // false with the parameter check's message in the ErrorCapture alive (odometry.*,
  // pose_filter.*); the side is then not set up. Beyond the odometry's and the filter's own
  // checks: counts_per_rev 0 (the odometry's angle mode: the frames carry counts) and, when
  // fused, fix_position_sd_m or fix_heading_sd_rad negative or not finite
  bool set_up(const RobotSideSpec& spec);
  // kInvalidMeasurement (m left as it was) when not set up, or for a period that is not > 0
  Status measure(const MeasurementFrame& f, ControllerMeasurement& m);
  const Odometry& odometry() const { return odo_; }

 private:
  RobotSideSpec spec_;
  Odometry odo_;
  PoseFilter filter_;
  Mat3 fix_cov_ = Mat3::Identity();
  bool ready_ = false, started_ = false;
  double t_last_s_ = 0.0;
};

}  // namespace nhtrack::wire
