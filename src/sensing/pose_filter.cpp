#include "nhtrack/sensing/pose_filter.hpp"

#include <Eigen/LU>
#include <cmath>

namespace nhtrack {

void PoseFilter::reset(const Pose& q0, std::size_t history) {
  mu_ = Vec3(q0.x, q0.y, q0.theta);
  p_.setZero();
  ring_.assign(std::max<std::size_t>(history, 1), Entry{mu_, p_, 0.0, 0.0});
  head_ = 0;
  count_ = 1;
}

void PoseFilter::set_geometry(double r_right_m, double r_left_m, double half_track_m,
                              double quantisation_sd_rad, double relative_sd) {
  r_right_ = r_right_m;
  r_left_ = r_left_m;
  half_track_ = half_track_m;
  q_sd_ = quantisation_sd_rad;
  rel_sd_ = relative_sd;
}

Vec2 PoseFilter::arc(double theta, double ds, double dth) {
  // sin/cos differences as products, accurate for small dth
  if (std::abs(dth) < 1e-9) {
    const double tm = theta + 0.5 * dth;
    return {ds * std::cos(tm), ds * std::sin(tm)};
  }
  const double k = ds * 2.0 * std::sin(0.5 * dth) / dth;  // chord length
  const double tm = theta + 0.5 * dth;
  return {k * std::cos(tm), k * std::sin(tm)};
}

void PoseFilter::propagate(Vec3& mu, Mat3& p, double ds, double dth, const Mat2& u) {
  const double tm = mu(2) + 0.5 * dth;
  const Vec2 d = arc(mu(2), ds, dth);
  Mat3 f = Mat3::Identity();
  f(0, 2) = -d(1);
  f(1, 2) = d(0);
  Eigen::Matrix<double, 3, 2> g;
  g << std::cos(tm), -0.5 * ds * std::sin(tm), std::sin(tm), 0.5 * ds * std::cos(tm), 0.0, 1.0;
  mu(0) += d(0);
  mu(1) += d(1);
  mu(2) += dth;
  p = f * p * f.transpose() + g * u * g.transpose();
}

void PoseFilter::predict_into(Vec3& mu, Mat3& p, double dr, double dl) const {
  const double ds = 0.5 * (r_right_ * dr + r_left_ * dl);
  const double dth = (r_right_ * dr - r_left_ * dl) / (2.0 * half_track_);
  Mat2 j;
  j << 0.5 * r_right_, 0.5 * r_left_, r_right_ / (2.0 * half_track_), -r_left_ / (2.0 * half_track_);
  const double sr = q_sd_ * q_sd_ + (rel_sd_ * dr) * (rel_sd_ * dr);
  const double sl = q_sd_ * q_sd_ + (rel_sd_ * dl) * (rel_sd_ * dl);
  const Mat2 u = j * Vec2(sr, sl).asDiagonal() * j.transpose();
  propagate(mu, p, ds, dth, u);
}

void PoseFilter::predict(double dphi_right_rad, double dphi_left_rad) {
  predict_into(mu_, p_, dphi_right_rad, dphi_left_rad);
  head_ = (head_ + 1) % ring_.size();
  ring_[head_] = Entry{mu_, p_, dphi_right_rad, dphi_left_rad};
  if (count_ < ring_.size()) ++count_;
}

bool PoseFilter::correct(std::size_t steps_ago, const Pose& z, const Mat3& rm) {
  if (steps_ago >= count_) return false;
  const std::size_t n = ring_.size();
  std::size_t at = (head_ + n - steps_ago) % n;
  Vec3 mu = ring_[at].mu;
  Mat3 p = ring_[at].p;
  Vec3 nu(z.x - mu(0), z.y - mu(1), z.theta - mu(2));
  nu(2) = wrap_angle(nu(2));
  const Mat3 s = p + rm;
  const Mat3 k = p * s.inverse();
  mu += k * nu;
  const Mat3 ik = Mat3::Identity() - k;
  p = ik * p * ik.transpose() + k * rm * k.transpose();
  ring_[at].mu = mu;
  ring_[at].p = p;
  // predict again the increments that came after the fix
  for (std::size_t i = 0; i < steps_ago; ++i) {
    at = (at + 1) % n;
    predict_into(mu, p, ring_[at].dphi_right, ring_[at].dphi_left);
    ring_[at].mu = mu;
    ring_[at].p = p;
  }
  mu_ = mu;
  p_ = p;
  return true;
}

}  // namespace nhtrack
