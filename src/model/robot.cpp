#include "nhtrack/model/robot.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "nhtrack/core/error.hpp"

namespace nhtrack {

real wrap_angle(real a) {
  if (a > -kPi && a <= kPi) return a;  // already in (-pi, pi]: what remainder would return
  real r = std::remainder(a, 2.0 * kPi);  // in [-pi, pi]
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

namespace {
void require_positive(const char* prefix, const char* name, real v) {
  if (!std::isfinite(v) || v <= 0.0)
    NHTRACK_THROW(InvalidInput(std::string(prefix) + "." + name, format_number(v),
                       "must be finite and > 0"));
}
void require_nonnegative(const char* prefix, const char* name, real v) {
  if (!std::isfinite(v) || v < 0.0)
    NHTRACK_THROW(InvalidInput(std::string(prefix) + "." + name, format_number(v),
                       "must be finite and >= 0"));
}
}  // namespace

void RobotParams::validate(const char* prefix) const {
  require_positive(prefix, "mass_kg", mass_kg);
  require_positive(prefix, "yaw_inertia_kg_m2", yaw_inertia_kg_m2);
  require_positive(prefix, "wheel_radius_m", wheel_radius_m);
  require_positive(prefix, "half_track_m", half_track_m);
  require_nonnegative(prefix, "friction_v_n_s_per_m", friction_v_n_s_per_m);
  require_nonnegative(prefix, "friction_w_n_m_s", friction_w_n_m_s);
  if (!std::isfinite(com_offset_m))
    NHTRACK_THROW(InvalidInput(std::string(prefix) + ".com_offset_m", format_number(com_offset_m),
                               "must be finite"));
}

WheelTorques wheel_torques_from_generalized(const RobotParams& p, const Vec2& tau_bar) {
  const real half_r = 0.5 * p.wheel_radius_m;
  const real turn = tau_bar(1) / p.half_track_m;
  return {half_r * (tau_bar(0) + turn), half_r * (tau_bar(0) - turn)};
}

Vec2 generalized_from_wheel_torques(const RobotParams& p, const WheelTorques& tau) {
  const real inv_r = 1.0 / p.wheel_radius_m;
  return {(tau.right_n_m + tau.left_n_m) * inv_r,
          p.half_track_m * (tau.right_n_m - tau.left_n_m) * inv_r};
}

bool saturate_wheels(const RobotParams& p, real limit, Vec2& tau_bar, WheelTorques& wheels) {
  wheels = wheel_torques_from_generalized(p, tau_bar);
  if (!(std::abs(wheels.right_n_m) > limit || std::abs(wheels.left_n_m) > limit)) return false;
  wheels.right_n_m = std::clamp(wheels.right_n_m, -limit, limit);
  wheels.left_n_m = std::clamp(wheels.left_n_m, -limit, limit);
  tau_bar = generalized_from_wheel_torques(p, wheels);
  return true;
}

real quantise_torque(real tau_n_m, real resolution_n_m) {
  if (!(resolution_n_m > 0.0)) return tau_n_m;
  return resolution_n_m * std::round(tau_n_m / resolution_n_m);
}

void quantise_command(const RobotParams& p, real resolution, real limit, WheelTorques& wheels,
                      Vec2& tau_bar) {
  wheels = {quantise_torque(wheels.right_n_m, resolution), quantise_torque(wheels.left_n_m, resolution)};
  if (std::abs(wheels.right_n_m) > limit) wheels.right_n_m = std::copysign(limit, wheels.right_n_m);
  if (std::abs(wheels.left_n_m) > limit) wheels.left_n_m = std::copysign(limit, wheels.left_n_m);
  tau_bar = generalized_from_wheel_torques(p, wheels);
}

Vec2 velocity_rate(const RobotParams& p, const Velocity& x2, const Vec2& tau_bar,
                   const Vec2& tau_bar_d) {
  const real d = p.com_offset_m;
  if (d == 0.0)
    return {(tau_bar(0) + tau_bar_d(0) - p.friction_v_n_s_per_m * x2.v) / p.mass_kg,
            (tau_bar(1) + tau_bar_d(1) - p.friction_w_n_m_s * x2.w) / p.yaw_inertia_kg_m2};
  // C(x2) x2 = M d (-w^2, v w)
  const real md = p.mass_kg * d;
  return {(tau_bar(0) + tau_bar_d(0) - p.friction_v_n_s_per_m * x2.v + md * x2.w * x2.w) / p.mass_kg,
          (tau_bar(1) + tau_bar_d(1) - p.friction_w_n_m_s * x2.w - md * x2.v * x2.w) /
              p.yaw_inertia_kg_m2};
}

}  // namespace nhtrack
