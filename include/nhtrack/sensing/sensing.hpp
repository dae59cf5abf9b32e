// Sensors between the plant and the controller: the controller reads a Measurement, never the
// plant's state (docs/sensing.md). Both plants (ideal, MuJoCo) feed the same Sensors object
// with the true pose and the wheel hinge angles at each control sample.
//
// Wheel kinematics (22) with the geometry odometry *assumes*:
//   r_R = r (1 + e_r + e_rR), r_L = r (1 + e_r + e_rL), R' = R (1 + e_R)
// (e_r = odometry.wheel_radius_error, e_rR, e_rL the per-wheel errors, e_R half_track_error):
//   v = (r_R wR + r_L wL) / 2 [m/s],   w = (r_R wR - r_L wL) / (2 R') [rad/s].
//
// Encoders. A wheel angle phi [rad] is read as floor(phi / q) q, q = 2 pi / counts_per_rev
// (counts_per_rev = 0: exact), so 0 <= phi - phi_q < q. The wheel speed at sample k is the
// backward difference (phi_q[k] - phi_q[k-1]) / h, h the control period, then, when
// velocity_filter_time_constant_s = T > 0, the first-order low-pass y += (1 - e^{-h/T})(u - y)
// (exact for an input held over the period). Before t = 0 the encoders are taken to have run at
// the initial wheel speeds: phi[-1] = phi[0] - h omega(0), y[-1] = omega(0).
//
// Odometry integrates the increments dphi_R, dphi_L of one period as an arc (the robot's own
// Odometry, control/odometry.hpp, fed with the quantised angles' differences):
//   ds = (r_R dphi_R + r_L dphi_L)/2, dth = (r_R dphi_R - r_L dphi_L)/(2 R'),
//   x += ds sinc-form: ds (sin(th + dth) - sin th)/dth, y += ds (cos th - cos(th + dth))/dth,
//   th += dth  (the limit ds cos th, ds sin th as dth -> 0),
// which is exact for a constant-curvature motion between samples with zero errors. It starts at
// the true initial pose.
//
// Localisation fixes are taken at the first control sample at or after each j / rate_hz
// (j = 0, 1, ...): the true pose plus N(0, position_sd_m^2) on x and y and N(0, heading_sd_rad^2)
// on theta. A fix taken at t arrives at the first control sample at or after t + latency_s.
//   pose: localization  the latest fix that has arrived is held (the initial pose before any);
//   pose: fused         an extended Kalman filter predicts with each odometry increment and
//                       corrects with each fix at the time it was taken, then re-predicts the
//                       increments since then (docs/sensing.md derives it; the robot's
//                       filter, control/pose_filter.hpp, with a ring sized by the latency).
//
// Noise (sensing.noise) is added last, to whatever the controller reads: N(0, sd^2) on x, y
// (position_sd_m) and theta (heading_sd_rad); on v: |v| velocity_relative_sd n1 +
// velocity_sd_m_per_s n2, on w: |w| velocity_relative_sd n3 + angular_velocity_sd_rad_per_s n4.
//
// Randomness: every source draws from its own stream, seeded from sensing.seed by splitmix64,
// so that the same seed gives the same run, and switching one source on does not change the
// draws of another. Normal deviates come from Box-Muller on 53-bit uniforms of mt19937_64
// (no implementation-defined distribution), identical on every platform.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "nhtrack/core/types.hpp"
#include "nhtrack/model/robot.hpp"
#include "nhtrack/control/odometry.hpp"
#include "nhtrack/control/pose_filter.hpp"

namespace nhtrack {

// truth: the plant's pose (today's behaviour, exactly); odometry: integrated from the encoders;
// localization: held noisy fixes; fused: odometry corrected by the fixes (Kalman filter).
enum class PoseSource { kTruth, kOdometry, kLocalization, kFused };
const char* to_string(PoseSource p);  // truth, odometry, localization, fused
// truth: the plant's (v, w); encoders: from the encoder wheel speeds through (22).
enum class VelocitySource { kTruth, kEncoders };
const char* to_string(VelocitySource v);  // truth, encoders

struct FusedSpec {
  // process noise of the filter: the relative standard deviation of one wheel increment
  double wheel_increment_relative_sd = 0.01;
};

struct EncoderSpec {
  long counts_per_rev = 0;                      // 0 = exact angles
  double velocity_filter_time_constant_s = 0.0;  // 0 = no filter
};

struct OdometrySpec {
  double wheel_radius_error = 0.0;        // relative, both wheels
  double right_wheel_radius_error = 0.0;  // relative, added for the right wheel
  double left_wheel_radius_error = 0.0;   // relative, added for the left wheel
  double half_track_error = 0.0;          // relative
};

struct LocalizationSpec {
  double rate_hz = 0.0;  // 0 = no fixes
  double position_sd_m = 0.0;
  double heading_sd_rad = 0.0;
  double latency_s = 0.0;
};

struct NoiseSpec {
  double position_sd_m = 0.0;
  double heading_sd_rad = 0.0;
  double velocity_relative_sd = 0.0;
  double velocity_sd_m_per_s = 0.0;
  double angular_velocity_sd_rad_per_s = 0.0;
  bool any() const {
    return position_sd_m > 0 || heading_sd_rad > 0 || velocity_relative_sd > 0 ||
           velocity_sd_m_per_s > 0 || angular_velocity_sd_rad_per_s > 0;
  }
};

struct SensingSpec {
  std::uint64_t seed = 0;
  PoseSource pose = PoseSource::kTruth;
  VelocitySource velocity = VelocitySource::kTruth;
  EncoderSpec encoders;
  OdometrySpec odometry;
  LocalizationSpec localization;
  NoiseSpec noise;
  FusedSpec fused;

  // true when the controller reads exactly the plant's state (every key at its default but seed)
  bool is_truth() const;
  // whether the encoders are read (odometry, fused, or velocity from encoders)
  bool uses_encoders() const {
    return pose == PoseSource::kOdometry || pose == PoseSource::kFused ||
           velocity == VelocitySource::kEncoders;
  }
  // Throws InvalidInput (fields under sensing.) for negative or non-finite deviations, a
  // negative count, relative errors <= -1, a localisation rate above control_rate_hz, or a
  // pose source that needs fixes without localization.rate_hz.
  void validate(double control_rate_hz) const;
};

// What the controller reads at one sample.
struct Measurement {
  Pose pose;
  Velocity x2;
};

// One normal stream (Box-Muller on mt19937_64).
class NormalStream {
 public:
  NormalStream() = default;
  NormalStream(std::uint64_t seed, std::uint64_t stream);
  double uniform();  // in (0, 1]
  double normal();   // N(0, 1)

 private:
  std::mt19937_64 g_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Wheel angles [rad] of a plant: integrated hinge angles, 0 at t = 0 on the ideal plant.
struct WheelAngles {
  double right_rad = 0.0;
  double left_rad = 0.0;
};

// The fused filter with its ring sized at reset (on the heap, at set-up): a scenario's latency
// may need more past estimates than PoseFilter's compile-time maximum. The same math
// (PoseFilterCore) as the robot's filter.
class DynamicPoseFilter : public PoseFilterCore {
 public:
  bool reset(const Pose& q0, std::size_t history) {
    if (ring_.size() < history) ring_.resize(history);
    return reset_ring(ring_.data(), ring_.size(), q0, history);
  }
  void predict(real dphi_right_rad, real dphi_left_rad) {
    predict_ring(ring_.data(), dphi_right_rad, dphi_left_rad);
  }
  bool correct(std::size_t steps_ago, const Pose& z, const Mat3& rm) {
    return correct_ring(ring_.data(), steps_ago, z, rm);
  }

 private:
  std::vector<PoseFilterEntry> ring_;
};

class Sensors {
 public:
  // h = control period [s]; robot = the true geometry (the odometry errors are relative to it)
  Sensors(const SensingSpec& spec, const RobotParams& robot, double period_s);

  // The first sample (t = 0): true pose and velocity, and the wheel angles.
  void start(const Pose& q, const Velocity& x2, const WheelAngles& phi, Measurement& out);
  // Sample k >= 1 at time t: reads the sensors into out. Allocates nothing.
  void sample(double t, const Pose& q, const Velocity& x2, const WheelAngles& phi,
              Measurement& out);

  const SensingSpec& spec() const { return spec_; }
  // quantised angle as the encoder reads it
  static double quantise(double phi, long counts_per_rev);
  // the encoder's count of an angle, floor(phi / q) (counts_per_rev > 0): what its counter
  // reads from 0 at phi = 0; quantise(phi) = count(phi) q
  static std::int64_t count(double phi, long counts_per_rev);
  // The fixes that arrived at the last sample, oldest first (what the robot's filter corrects
  // with: taken steps_ago samples before this one). At most kMaxArrivals are kept a sample
  // (arrivals() counts all of them).
  struct ArrivedFix {
    std::size_t steps_ago = 0;
    Pose z;
  };
  static constexpr std::size_t kMaxArrivals = 4;
  std::size_t arrivals() const { return arrivals_; }
  const ArrivedFix& arrival(std::size_t i) const { return arrived_[i]; }
  // the estimate of the fused filter (its covariance), for tests
  const DynamicPoseFilter& filter() const { return filter_; }
  // odometry's pose (integrated from the encoders), for tests
  const Pose& odometry_pose() const { return odom_.pose(); }

 private:
  void read_encoders(const WheelAngles& phi, double& d_right, double& d_left);
  void localise(double t, const Pose& q);
  void add_noise(Measurement& m);
  Velocity encoder_velocity() const;

  SensingSpec spec_;
  double h_;
  double r_right_, r_left_, half_track_;  // assumed geometry
  double true_radius_, true_half_track_;  // the plant's
  double lp_alpha_ = 1.0;                 // 1 - exp(-h/T), 1 without a filter
  WheelAngles last_q_;                    // last quantised angles
  double speed_right_ = 0.0, speed_left_ = 0.0;  // filtered wheel speeds [rad/s]
  Odometry odom_;  // on the assumed geometry, fed with angles (update_angles)
  Pose held_fix_;
  long next_fix_ = 0;   // index j of the next fix to take
  long step_ = 0;       // sample index k
  // fixes taken and not yet arrived: (arrival time, take step, pose); a ring (no allocation)
  struct PendingFix {
    double arrive_s;
    long step;
    Pose pose;
  };
  std::vector<PendingFix> pending_;
  std::size_t pending_head_ = 0, pending_size_ = 0;
  ArrivedFix arrived_[kMaxArrivals];
  std::size_t arrivals_ = 0;
  DynamicPoseFilter filter_;
  NormalStream fix_noise_, read_noise_;
};

}  // namespace nhtrack
