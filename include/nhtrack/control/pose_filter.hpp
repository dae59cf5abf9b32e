// The `fused` pose estimate: an extended Kalman filter over q = (x [m], y [m], theta [rad]),
// predicted with each period's odometry increments and corrected with each localisation fix at
// the time the fix was taken (docs/sensing.md derives it). Part of the controller library
// (nhtrack::controller: Eigen alone, no heap, no exceptions needed; docs/deploy.md, "Odometry
// and the fused pose on the robot"); the simulator's Sensors runs the same math.
//
// Prediction with the wheel increments (dphi_R, dphi_L) [rad] of one period, through the
// assumed geometry (wheel radii r_R, r_L [m], half track R' [m]): ds = (r_R dphi_R + r_L
// dphi_L)/2 [m], dth = (r_R dphi_R - r_L dphi_L)/(2 R') [rad]. The mean moves along the exact
// arc (dx, dy, dth) (arc() below). With theta_m = theta + dth/2,
//   F = d q+/d q = [[1, 0, -dy], [0, 1, dx], [0, 0, 1]],
//   G = d q+/d (ds, dth) = [[cos theta_m, -ds/2 sin theta_m], [sin theta_m, ds/2 cos theta_m], [0, 1]],
//   U = J diag(s_R^2, s_L^2) J^T,  J = [[r_R/2, r_L/2], [r_R/(2R'), -r_L/(2R')]],
//   s_i^2 = quantisation_sd_rad^2 + (wheel_increment_relative_sd dphi_i)^2  [rad^2],
//   P+ = F P F^T + G U G^T.
// Correction with a fix z (H = I, covariance Rm = diag(sp^2, sp^2, sh^2) [m^2, m^2, rad^2]):
//   nu = z - q (heading wrapped to (-pi, pi]), S = P + Rm, K = P S^{-1}, q += K nu,
//   P = (I - K) P (I - K)^T + K Rm K^T  (Joseph form: symmetric and PSD in floating point).
// A fix taken n predictions ago is applied to the estimate of that time, kept in a ring of
// the last `history` estimates and increments, and the n increments since are predicted again.
// The initial pose is known: P(0) = 0.
//
// The ring: BasicPoseFilter<N> holds N entries in place (PoseFilter: N = 64, 64 entries of
// 14 reals, 3.6 kB in float); reset's history (the fix latency in periods, plus 2) must be
// between 1 and N. The per-period calls (predict, correct) allocate nothing, throw nothing and
// make no virtual call. Parameter checks (set_geometry, reset) follow the controller's rule
// (core/error.hpp): with exceptions they throw InvalidInput "FIELD: VALUE: rule"; without
// (-fno-exceptions) they return false, leave the filter as it was and record the same message
// in the ErrorCapture alive.
#pragma once

#include <array>
#include <cstddef>

#include "nhtrack/core/types.hpp"

namespace nhtrack {

// One entry of the ring: the estimate after this entry's prediction, and its increments [rad].
struct PoseFilterEntry {
  Vec3 mu;
  Mat3 p;
  real dphi_right = 0.0, dphi_left = 0.0;
};

// The filter's math on a ring of entries held by the caller (BasicPoseFilter holds a fixed
// one; the simulator's Sensors one sized by the scenario's latency, sensing.hpp).
class PoseFilterCore {
 public:
  // The assumed geometry and the process noise: wheel radii [m] and half track [m] finite and
  // > 0, quantisation_sd_rad (one increment's quantisation error [rad]) and
  // wheel_increment_relative_sd finite and >= 0. true when accepted (see above for false).
  bool set_geometry(real wheel_radius_right_m, real wheel_radius_left_m, real half_track_m,
                    real quantisation_sd_rad, real wheel_increment_relative_sd);

  Pose pose() const { return {mu_(0), mu_(1), mu_(2)}; }
  const Mat3& covariance() const { return p_; }  // [m^2, m^2 rad; ..., rad^2]
  std::size_t history() const { return history_; }

  // One prediction of (mu, P) with arc increments (ds [m], dth [rad]) and their covariance U.
  static void propagate(Vec3& mu, Mat3& p, real ds, real dth, const Mat2& u);
  // The exact-arc displacement (dx, dy) [m] in the world for a start heading theta [rad]:
  //   chord k = ds * 2 sin(dth/2) / dth (k = ds when |dth| < 1e-9), (dx, dy) = k (cos, sin)(theta + dth/2),
  // the same as ds (sin(th + dth) - sin th)/dth, ds (cos th - cos(th + dth))/dth, and exact for
  // a constant-curvature motion.
  static Vec2 arc(real theta, real ds, real dth);
  // The arc of wheel increments (dphi_R, dphi_L) [rad]: (ds [m], dth [rad]) as above.
  static Vec2 arc_increments(real r_right_m, real r_left_m, real half_track_m, real dphi_right_rad,
                             real dphi_left_rad);

 protected:
  // ring: capacity entries; history between 1 and capacity (pose_filter.history otherwise)
  bool reset_ring(PoseFilterEntry* ring, std::size_t capacity, const Pose& q0, std::size_t history);
  void predict_ring(PoseFilterEntry* ring, real dphi_right_rad, real dphi_left_rad);
  bool correct_ring(PoseFilterEntry* ring, std::size_t steps_ago, const Pose& z, const Mat3& rm);

 private:
  void predict_into(Vec3& mu, Mat3& p, real dr, real dl) const;

  Vec3 mu_ = Vec3::Zero();
  Mat3 p_ = Mat3::Zero();
  real r_right_ = 0.1, r_left_ = 0.1, half_track_ = 0.25, q_sd_ = 0.0, rel_sd_ = 0.0;
  std::size_t history_ = 1;  // entries of the ring in use
  std::size_t head_ = 0;     // index of the newest entry
  std::size_t count_ = 1;    // valid entries
};

template <std::size_t MaxHistory>
class BasicPoseFilter : public PoseFilterCore {
  static_assert(MaxHistory >= 1, "the ring holds at least the current estimate");

 public:
  static constexpr std::size_t kMaxHistory = MaxHistory;

  BasicPoseFilter() { reset_ring(ring_.data(), MaxHistory, Pose{}, 1); }
  // The known initial pose q0 (P = 0) and how many past estimates are kept: history between 1
  // and kMaxHistory (the fix latency in periods, plus 2). true when accepted.
  bool reset(const Pose& q0, std::size_t history) {
    return reset_ring(ring_.data(), MaxHistory, q0, history);
  }
  // One period's wheel angle increments [rad] (Odometry's dphi_right_rad, dphi_left_rad).
  void predict(real dphi_right_rad, real dphi_left_rad) {
    predict_ring(ring_.data(), dphi_right_rad, dphi_left_rad);
  }
  // A fix z taken `steps_ago` predictions ago (0 = now) with covariance rm (non-singular
  // P + rm: give exact fixes a floor); false (nothing changed) when that is older than the ring.
  bool correct(std::size_t steps_ago, const Pose& z, const Mat3& rm) {
    return correct_ring(ring_.data(), steps_ago, z, rm);
  }

 private:
  std::array<PoseFilterEntry, MaxHistory> ring_;
};

// The robot's filter: up to 64 past estimates (a latency of 62 periods: 0.62 s at 100 Hz).
using PoseFilter = BasicPoseFilter<64>;

}  // namespace nhtrack
