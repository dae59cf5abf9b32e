// The `fused` pose estimate: an extended Kalman filter over q = (x [m], y [m], theta [rad]),
// predicted with each period's odometry increments and corrected with each localisation fix at
// the time the fix was taken (docs/sensing.md derives it).
//
// Prediction with the wheel increments (dphi_R, dphi_L) [rad] of one period, through the
// assumed geometry (sensing.hpp): ds = (r_R dphi_R + r_L dphi_L)/2, dth = (r_R dphi_R -
// r_L dphi_L)/(2 R'). The mean moves along the exact arc (dx, dy, dth). With
// theta_m = theta + dth/2,
//   F = d q+/d q = [[1, 0, -dy], [0, 1, dx], [0, 0, 1]],
//   G = d q+/d (ds, dth) = [[cos theta_m, -ds/2 sin theta_m], [sin theta_m, ds/2 cos theta_m], [0, 1]],
//   U = J diag(s_R^2, s_L^2) J^T,  J = [[r_R/2, r_L/2], [r_R/(2R'), -r_L/(2R')]],
//   s_i^2 = quantisation_sd_rad^2 + (wheel_increment_relative_sd dphi_i)^2,
//   P+ = F P F^T + G U G^T.
// Correction with a fix z (H = I, covariance Rm = diag(sp^2, sp^2, sh^2)):
//   nu = z - q (heading wrapped to (-pi, pi]), S = P + Rm, K = P S^{-1}, q += K nu,
//   P = (I - K) P (I - K)^T + K Rm K^T  (Joseph form: symmetric and PSD in floating point).
// A fix taken n predictions ago is applied to the estimate of that time, kept in a ring of
// the last `history` estimates and increments, and the n increments since are predicted again.
// The initial pose is known: P(0) = 0.
#pragma once

#include <cstddef>
#include <vector>

#include "nhtrack/core/types.hpp"

namespace nhtrack {

struct FusedSpec {
  // process noise of the filter: the relative standard deviation of one wheel increment
  double wheel_increment_relative_sd = 0.01;
};

class PoseFilter {
 public:
  // history >= 1: how many past estimates are kept (the latency in periods, plus 2)
  void reset(const Pose& q0, std::size_t history);
  void set_geometry(double r_right_m, double r_left_m, double half_track_m,
                    double quantisation_sd_rad, double relative_sd);
  void predict(double dphi_right_rad, double dphi_left_rad);
  // a fix taken `steps_ago` predictions ago (0 = now); false when that is older than the ring
  bool correct(std::size_t steps_ago, const Pose& z, const Mat3& rm);

  Pose pose() const { return {mu_(0), mu_(1), mu_(2)}; }
  const Mat3& covariance() const { return p_; }

  // One prediction of (mu, P) with arc increments (ds [m], dth [rad]) and their covariance U.
  static void propagate(Vec3& mu, Mat3& p, double ds, double dth, const Mat2& u);
  // The exact-arc displacement (dx, dy) in the world for a start heading theta.
  static Vec2 arc(double theta, double ds, double dth);

 private:
  struct Entry {
    Vec3 mu;  // after this entry's prediction
    Mat3 p;
    double dphi_right, dphi_left;
  };
  void predict_into(Vec3& mu, Mat3& p, double dr, double dl) const;

  Vec3 mu_ = Vec3::Zero();
  Mat3 p_ = Mat3::Zero();
  double r_right_ = 0.1, r_left_ = 0.1, half_track_ = 0.25, q_sd_ = 0.0, rel_sd_ = 0.0;
  std::vector<Entry> ring_;
  std::size_t head_ = 0;   // index of the newest entry
  std::size_t count_ = 0;  // valid entries
};

}  // namespace nhtrack
