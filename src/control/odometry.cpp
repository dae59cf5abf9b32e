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
  pose_ = q0;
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
  if (!valid_ || p_.counts_per_rev <= 0) return Status::kInvalidMeasurement;
  const std::int64_t dr = count_increment(counts_right, last_right_, p_.counter_bits);
  const std::int64_t dl = count_increment(counts_left, last_left_, p_.counter_bits);
  const Status s = update_angles(static_cast<real>(dr) * rad_per_count_,
                                 static_cast<real>(dl) * rad_per_count_, dt_s, out);
  if (s != Status::kOk) return s;
  last_right_ = counts_right;
  last_left_ = counts_left;
  out.dcounts_right = dr;
  out.dcounts_left = dl;
  return Status::kOk;
}

Status Odometry::update_angles(real dphi_right_rad, real dphi_left_rad, double dt_s,
                               OdometryStep& out) {
  if (!valid_ || !(std::isfinite(dt_s) && dt_s > 0.0)) return Status::kInvalidMeasurement;
  const Vec2 a = PoseFilterCore::arc_increments(p_.wheel_radius_right_m, p_.wheel_radius_left_m,
                                                p_.half_track_m, dphi_right_rad, dphi_left_rad);
  const real ds = a(0), dth = a(1);
  const Vec2 d = PoseFilterCore::arc(pose_.theta, ds, dth);
  pose_.x += d(0);
  pose_.y += d(1);
  pose_.theta += dth;
  out.dcounts_right = out.dcounts_left = 0;
  out.dphi_right_rad = dphi_right_rad;
  out.dphi_left_rad = dphi_left_rad;
  out.ds_m = ds;
  out.dtheta_rad = dth;
  out.pose = pose_;
  const real dt = static_cast<real>(dt_s);  // (a float division on a single-precision FPU)
  out.velocity = {ds / dt, dth / dt};
  return Status::kOk;
}

}  // namespace nhtrack
