// Odometry from wheel encoder counts, for the robot's loop (nhtrack::controller: Eigen alone,
// no heap, no exceptions needed; docs/deploy.md, "Odometry and the fused pose on the robot").
// The simulator's Sensors runs the same object on its modelled encoders (sensing.hpp).
//
// Counts. Each wheel's encoder is a hardware counter of counter_bits bits that wraps modulo
// 2^counter_bits (a 32-bit one from INT32_MAX to INT32_MIN, or from 0xFFFFFFFF to 0; a 16-bit
// timer from 65535 to 0). A reading may be passed signed or unsigned: only its value modulo
// 2^counter_bits counts. The increment of one period is
//   dn = ((n_k - n_{k-1}) mod 2^b), taken in [-2^(b-1), 2^(b-1))  [counts],
// exact as long as a wheel turns less than half the counter's range in one period. Positive
// counts are the wheel turning forward (the robot's +x for both wheels; invert a mirrored
// encoder's reading before the call).
//
// Wheel angles and the arc. With c = counts_per_rev (per wheel revolution, after any gearbox),
//   dphi_i = 2 pi dn_i / c  [rad],
//   ds = (r_R dphi_R + r_L dphi_L) / 2  [m],   dth = (r_R dphi_R - r_L dphi_L) / (2 R)  [rad]
// (r_R, r_L the wheel radii [m], R the half track [m]; the right wheel faster turns the robot
// counter-clockwise, +theta), and the pose moves along the exact arc
//   theta_m = theta + dth/2,  k = ds 2 sin(dth/2) / dth  (k = ds for |dth| < 1e-9),
//   x += k cos theta_m,  y += k sin theta_m,  theta += dth   (PoseFilterCore::arc),
// exact for a motion of constant curvature over the period. theta is continuous (not wrapped).
//
// Long runs in float (update, from counts). The heading is not summed: with the counts since
// reset N_R = sum dn_R, N_L = sum dn_L (integers, exact),
//   theta = theta_0 + (r_R (N_R - N_L) + (r_R - r_L) N_L) (2 pi / c) / (2 R),
// one rounding whatever the run's length (a float sum of 3.6 million 1 kHz increments onto a
// heading of hundreds of radians would lose most of each increment), and x, y are compensated
// (Kahan) sums of the arcs, their rounding carried to the next period. update_angles sums
// plainly (the simulator's Sensors, in double).
//
// Velocities over the measured period dt [s] (given by the caller at each call, the time
// between this reading and the last: a loop that jitters stays exact on average):
//   v = ds / dt  [m/s],   w = dth / dt  [rad/s]
// the mean velocities over the period (the increments' backward difference; filter them
// outside when the counts are coarse). dt is a double in every build (core/types.hpp).
//
// update() allocates nothing, throws nothing and makes no virtual call. A dt that is not
// finite and > 0 is Status::kInvalidMeasurement: nothing changes, and the next accepted call
// integrates everything since the last accepted one (the counts are absolute). (Angles given to
// update_angles that are not finite go into the pose, as a diverged simulation's do.) The parameter checks (constructor, set_params) throw InvalidInput
// "odometry.FIELD: VALUE: rule" with exceptions; without, the same message goes to the
// ErrorCapture alive and the object is !valid() (update then returns kInvalidMeasurement).
#pragma once

#include <cstdint>

#include "nhtrack/core/error.hpp"
#include "nhtrack/core/types.hpp"

namespace nhtrack {

struct OdometryParams {
  real wheel_radius_right_m = 0.1;  // r_R, finite and > 0
  real wheel_radius_left_m = 0.1;   // r_L, finite and > 0
  real half_track_m = 0.25;         // R, finite and > 0
  // counts per wheel revolution, >= 0; 0: the encoders give angles, update_angles only
  std::int64_t counts_per_rev = 4096;
  int counter_bits = 32;  // the counter's width, 2 to 64
};

// What one period gave.
struct OdometryStep {
  std::int64_t dcounts_right = 0, dcounts_left = 0;  // dn [counts] (0 from update_angles)
  real dphi_right_rad = 0.0, dphi_left_rad = 0.0;    // wheel angle increments
  real ds_m = 0.0, dtheta_rad = 0.0;                 // the arc
  Pose pose;                                         // after the period
  Velocity velocity;                                 // (ds / dt, dth / dt)
};

class Odometry {
 public:
  explicit Odometry(const OdometryParams& p = {});
  // true when accepted (without exceptions: false, the odometry left as it was)
  bool set_params(const OdometryParams& p);
  bool valid() const { return valid_; }
  const OdometryParams& params() const { return p_; }

  // The pose at the readings (counts_right, counts_left) (the same counters update reads).
  void reset(const Pose& q0, std::int64_t counts_right = 0, std::int64_t counts_left = 0);
  // One period: the counters' readings now and the time since the last reading [s].
  // kInvalidMeasurement with counts_per_rev = 0.
  Status update(std::int64_t counts_right, std::int64_t counts_left, double dt_s,
                OdometryStep& out);
  // One period from wheel angle increments [rad] (encoders read as angles; the simulator's).
  Status update_angles(real dphi_right_rad, real dphi_left_rad, double dt_s, OdometryStep& out);

  const Pose& pose() const { return pose_; }

  // dn: the increment from reading `last` to reading `now` of a counter of `bits` bits
  static std::int64_t count_increment(std::int64_t now, std::int64_t last, int bits);
  // the body velocity (v [m/s], w [rad/s]) of wheel speeds [rad/s] through a geometry (22)
  static Velocity body_velocity(real r_right_m, real r_left_m, real half_track_m,
                                real omega_right_rad_per_s, real omega_left_rad_per_s);

 private:
  // out's increments, arc (ds, dth), pose and velocities over dt_s
  void fill(OdometryStep& out, real dphi_right_rad, real dphi_left_rad, const Vec2& arc,
            double dt_s) const;

  OdometryParams p_;
  bool valid_ = false;
  real rad_per_count_ = 0.0;  // 2 pi / counts_per_rev
  Pose pose_, pose0_;
  std::int64_t last_right_ = 0, last_left_ = 0;
  std::int64_t total_right_ = 0, total_left_ = 0;  // N_R, N_L: counts since reset
  real carry_x_ = 0.0, carry_y_ = 0.0;             // the compensated sums' rounding [m]
};

}  // namespace nhtrack
