// Odometry from wheel encoder counts (include/nhtrack/control/odometry.hpp): per-period code of
// the controller library, and its parameter checks.
#include "nhtrack/control/odometry.hpp"

#include <cmath>
#include <string>

#include "nhtrack/control/pose_filter.hpp"

namespace nhtrack {
namespace {

void check_params(const OdometryParams& p) {
  const struct {
    const char* field;
    real v;
  } lengths[3] = {{"odometry.wheel_radius_right_m", p.wheel_radius_right_m},
                  {"odometry.wheel_radius_left_m", p.wheel_radius_left_m},
                  {"odometry.half_track_m", p.half_track_m}};
  for (const auto& l : lengths)
    if (!(std::isfinite(l.v) && l.v > 0.0))
      NHTRACK_THROW(InvalidInput(l.field, format_number(l.v), "must be finite and > 0"));
  if (p.counter_bits < 2 || p.counter_bits > 64)
    NHTRACK_THROW(InvalidInput("odometry.counter_bits", std::to_string(p.counter_bits),
                               "must be between 2 and 64 (the hardware counter's width)"));
  if (p.counts_per_rev < 0)
    NHTRACK_THROW(InvalidInput("odometry.counts_per_rev", std::to_string(p.counts_per_rev),
                               "must be >= 0 (0 = the encoders give angles: update_angles)"));
}

}  // namespace

Odometry::Odometry(const OdometryParams& p) { set_params(p); }

bool Odometry::set_params(const OdometryParams& p) {
  {
    ErrorCapture check{ErrorCapture::Internal{}};
    check_params(p);
    if (check.failed()) return false;  // (without exceptions) left as it was
  }
  p_ = p;
  rad_per_count_ = p.counts_per_rev > 0 ? 2.0 * kPi / static_cast<real>(p.counts_per_rev) : 0.0;
  valid_ = true;
  return true;
}

void Odometry::reset(const Pose& q0, std::int64_t counts_right, std::int64_t counts_left) {
  pose_ = pose0_ = q0;
  total_right_ = total_left_ = 0;
  carry_x_ = carry_y_ = 0.0;
  last_right_ = counts_right;
  last_left_ = counts_left;
}

std::int64_t Odometry::count_increment(std::int64_t now, std::int64_t last, int bits) {
  // unsigned arithmetic wraps modulo 2^64; the conversion back is modulo 2^64 too (C++20)
  const std::uint64_t d = static_cast<std::uint64_t>(now) - static_cast<std::uint64_t>(last);
  if (bits >= 64) return static_cast<std::int64_t>(d);
  const std::uint64_t range = std::uint64_t{1} << bits;
  const std::uint64_t u = d & (range - 1);
  return u >= range / 2 ? -static_cast<std::int64_t>(range - u) : static_cast<std::int64_t>(u);
}

Velocity Odometry::body_velocity(real r_right_m, real r_left_m, real half_track_m,
                                 real omega_right_rad_per_s, real omega_left_rad_per_s) {
  const Vec2 a = PoseFilterCore::arc_increments(r_right_m, r_left_m, half_track_m,
                                                omega_right_rad_per_s, omega_left_rad_per_s);
  return {a(0), a(1)};
}

Status Odometry::update(std::int64_t counts_right, std::int64_t counts_left, double dt_s,
                        OdometryStep& out) {
  if (!valid_ || p_.counts_per_rev <= 0 || !(std::isfinite(dt_s) && dt_s > 0.0))
    return Status::kInvalidMeasurement;
  const std::int64_t dr = count_increment(counts_right, last_right_, p_.counter_bits);
  const std::int64_t dl = count_increment(counts_left, last_left_, p_.counter_bits);
  const real dphi_r = static_cast<real>(dr) * rad_per_count_;
  const real dphi_l = static_cast<real>(dl) * rad_per_count_;
  const Vec2 a = PoseFilterCore::arc_increments(p_.wheel_radius_right_m, p_.wheel_radius_left_m,
                                                p_.half_track_m, dphi_r, dphi_l);
  const Vec2 d = PoseFilterCore::arc(pose_.theta, a(0), a(1));
  // x, y: compensated sums (the rounding of each addition carried into the next)
  const auto add = [](real& sum, real& carry, real x) {
    const real y = x - carry;
    const real t = sum + y;
    carry = (t - sum) - y;
    sum = t;
  };
  add(pose_.x, carry_x_, d(0));
  add(pose_.y, carry_y_, d(1));
  // theta from the counts since reset: one rounding, whatever the run's length
  total_right_ += dr;
  total_left_ += dl;
  const real rr = p_.wheel_radius_right_m, rl = p_.wheel_radius_left_m;
  pose_.theta = pose0_.theta + (rr * static_cast<real>(total_right_ - total_left_) +
                                (rr - rl) * static_cast<real>(total_left_)) *
                                   rad_per_count_ / (2.0 * p_.half_track_m);
  last_right_ = counts_right;
  last_left_ = counts_left;
  fill(out, dphi_r, dphi_l, a, dt_s);
  out.dcounts_right = dr;
  out.dcounts_left = dl;
  return Status::kOk;
}

Status Odometry::update_angles(real dphi_right_rad, real dphi_left_rad, double dt_s,
                               OdometryStep& out) {
  if (!valid_ || !(std::isfinite(dt_s) && dt_s > 0.0)) return Status::kInvalidMeasurement;
  const Vec2 a = PoseFilterCore::arc_increments(p_.wheel_radius_right_m, p_.wheel_radius_left_m,
                                                p_.half_track_m, dphi_right_rad, dphi_left_rad);
  const Vec2 d = PoseFilterCore::arc(pose_.theta, a(0), a(1));
  pose_.x += d(0);
  pose_.y += d(1);
  pose_.theta += a(1);
  fill(out, dphi_right_rad, dphi_left_rad, a, dt_s);
  return Status::kOk;
}

void Odometry::fill(OdometryStep& out, real dphi_right_rad, real dphi_left_rad, const Vec2& arc,
                    double dt_s) const {
  out.dcounts_right = out.dcounts_left = 0;
  out.dphi_right_rad = dphi_right_rad;
  out.dphi_left_rad = dphi_left_rad;
  out.ds_m = arc(0);
  out.dtheta_rad = arc(1);
  out.pose = pose_;
  const real dt = static_cast<real>(dt_s);  // (a float division on a single-precision FPU)
  out.velocity = {arc(0) / dt, arc(1) / dt};
}

}  // namespace nhtrack
