// The fused pose filter's math (include/nhtrack/control/pose_filter.hpp): per-period code, in
// the controller library; the parameter checks are here too (two small functions).
#include "nhtrack/control/pose_filter.hpp"

#include <Eigen/LU>
#include <cmath>
#include <string>

#include "nhtrack/core/error.hpp"

namespace nhtrack {
namespace {

void check_positive(const char* field, real v) {
  if (!(std::isfinite(v) && v > 0.0))
    NHTRACK_THROW(InvalidInput(field, format_number(v), "must be finite and > 0"));
}
void check_nonneg(const char* field, real v) {
  if (!(std::isfinite(v) && v >= 0.0))
    NHTRACK_THROW(InvalidInput(field, format_number(v), "must be finite and >= 0"));
}
void check_geometry(real rr, real rl, real ht, real qsd, real rel) {
  check_positive("pose_filter.wheel_radius_right_m", rr);
  check_positive("pose_filter.wheel_radius_left_m", rl);
  check_positive("pose_filter.half_track_m", ht);
  check_nonneg("pose_filter.quantisation_sd_rad", qsd);
  check_nonneg("pose_filter.wheel_increment_relative_sd", rel);
}
void check_reset(const Pose& q0, std::size_t history, std::size_t capacity) {
  if (!(std::isfinite(q0.x) && std::isfinite(q0.y) && std::isfinite(q0.theta)))
    NHTRACK_THROW(InvalidInput("pose_filter.initial_pose",
                               "[" + format_number(q0.x) + ", " + format_number(q0.y) + ", " +
                                   format_number(q0.theta) + "]",
                               "must be finite"));
  if (history < 1 || history > capacity)
    NHTRACK_THROW(InvalidInput("pose_filter.history", std::to_string(history),
                               "must be between 1 and " + std::to_string(capacity) +
                                   " (the filter's ring; the fix latency in periods, plus 2)"));
}

}  // namespace

bool PoseFilterCore::set_geometry(real wheel_radius_right_m, real wheel_radius_left_m,
                                  real half_track_m, real quantisation_sd_rad,
                                  real wheel_increment_relative_sd) {
  {
    ErrorCapture check{ErrorCapture::Internal{}};
    check_geometry(wheel_radius_right_m, wheel_radius_left_m, half_track_m, quantisation_sd_rad,
                   wheel_increment_relative_sd);
    if (check.failed()) return false;  // (without exceptions) the filter is left as it was
  }
  r_right_ = wheel_radius_right_m;
  r_left_ = wheel_radius_left_m;
  half_track_ = half_track_m;
  q_sd_ = quantisation_sd_rad;
  rel_sd_ = wheel_increment_relative_sd;
  return true;
}

bool PoseFilterCore::reset_ring(PoseFilterEntry* ring, std::size_t capacity, const Pose& q0,
                                std::size_t history) {
  {
    ErrorCapture check{ErrorCapture::Internal{}};
    check_reset(q0, history, capacity);
    if (check.failed()) return false;
  }
  mu_ = Vec3(q0.x, q0.y, q0.theta);
  p_.setZero();
  history_ = history;
  for (std::size_t i = 0; i < history; ++i) ring[i] = PoseFilterEntry{mu_, p_, 0.0, 0.0};
  head_ = 0;
  count_ = 1;
  return true;
}

Vec2 PoseFilterCore::arc(real theta, real ds, real dth) {
  // sin/cos differences as products, accurate for small dth
  if (std::abs(dth) < 1e-9) {
    const real tm = theta + 0.5 * dth;
    return {ds * std::cos(tm), ds * std::sin(tm)};
  }
  const real k = ds * 2.0 * std::sin(0.5 * dth) / dth;  // chord length
  const real tm = theta + 0.5 * dth;
  return {k * std::cos(tm), k * std::sin(tm)};
}

Vec2 PoseFilterCore::arc_increments(real r_right_m, real r_left_m, real half_track_m,
                                    real dphi_right_rad, real dphi_left_rad) {
  return {0.5 * (r_right_m * dphi_right_rad + r_left_m * dphi_left_rad),
          (r_right_m * dphi_right_rad - r_left_m * dphi_left_rad) / (2.0 * half_track_m)};
}

void PoseFilterCore::propagate(Vec3& mu, Mat3& p, real ds, real dth, const Mat2& u) {
  const real tm = mu(2) + 0.5 * dth;
  const Vec2 d = arc(mu(2), ds, dth);
  Mat3 f = Mat3::Identity();
  f(0, 2) = -d(1);
  f(1, 2) = d(0);
  Eigen::Matrix<real, 3, 2> g;
  g << std::cos(tm), -0.5 * ds * std::sin(tm), std::sin(tm), 0.5 * ds * std::cos(tm), 0.0, 1.0;
  mu(0) += d(0);
  mu(1) += d(1);
  mu(2) += dth;
  p = f * p * f.transpose() + g * u * g.transpose();
}

void PoseFilterCore::predict_into(Vec3& mu, Mat3& p, real dr, real dl) const {
  const Vec2 a = arc_increments(r_right_, r_left_, half_track_, dr, dl);
  Mat2 j;
  j << 0.5 * r_right_, 0.5 * r_left_, r_right_ / (2.0 * half_track_), -r_left_ / (2.0 * half_track_);
  const real sr = q_sd_ * q_sd_ + (rel_sd_ * dr) * (rel_sd_ * dr);
  const real sl = q_sd_ * q_sd_ + (rel_sd_ * dl) * (rel_sd_ * dl);
  const Mat2 u = j * Vec2(sr, sl).asDiagonal() * j.transpose();
  propagate(mu, p, a(0), a(1), u);
}

void PoseFilterCore::predict_ring(PoseFilterEntry* ring, real dphi_right_rad, real dphi_left_rad) {
  predict_into(mu_, p_, dphi_right_rad, dphi_left_rad);
  head_ = (head_ + 1) % history_;
  ring[head_] = PoseFilterEntry{mu_, p_, dphi_right_rad, dphi_left_rad};
  if (count_ < history_) ++count_;
}

bool PoseFilterCore::correct_ring(PoseFilterEntry* ring, std::size_t steps_ago, const Pose& z,
                                  const Mat3& rm) {
  if (steps_ago >= count_) return false;
  const std::size_t n = history_;
  std::size_t at = (head_ + n - steps_ago) % n;
  Vec3 mu = ring[at].mu;
  Mat3 p = ring[at].p;
  Vec3 nu(z.x - mu(0), z.y - mu(1), z.theta - mu(2));
  nu(2) = wrap_angle(nu(2));
  const Mat3 s = p + rm;
  const Mat3 k = p * s.inverse();
  mu += k * nu;
  const Mat3 ik = Mat3::Identity() - k;
  p = ik * p * ik.transpose() + k * rm * k.transpose();
  ring[at].mu = mu;
  ring[at].p = p;
  // predict again the increments that came after the fix
  for (std::size_t i = 0; i < steps_ago; ++i) {
    at = (at + 1) % n;
    predict_into(mu, p, ring[at].dphi_right, ring[at].dphi_left);
    ring[at].mu = mu;
    ring[at].p = p;
  }
  mu_ = mu;
  p_ = p;
  return true;
}

}  // namespace nhtrack
