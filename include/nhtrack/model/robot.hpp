// Differential-drive robot: kinematics (paper eqs. 5, 7a), reduced dynamics (6), wheel map (22).
//
// Kinematics (7a), with q = (x, y, theta) and x2 = (v, w):
//   dx/dt = v cos(theta),  dy/dt = v sin(theta),  dtheta/dt = w.
//
// Reduced dynamics (6) with viscous friction G(x2) = (b_v v, b_w w) and the centre-of-mass
// offset term C(x2) (docs/derivation.md section 13):
//   Mbar dx2/dt + C(x2) x2 + G(x2) = tau_bar + tau_bar_d,   Mbar = diag(M, I),
//   C(x2) = M d [[0, -w], [w, 0]]   (skew: e^T C e = 0 for every e),
// i.e. M dv/dt - M d w^2 = ...,  I dw/dt + M d v w = ...,
// where M [kg] is the mass, I [kg m^2] the yaw inertia about the axle midpoint, d [m] the
// distance of the centre of mass ahead of the axle midpoint along the body x axis (M d [kg m]
// is the first moment of the mass about the axle; d = 0, the paper's C = 0, by default),
// tau_bar_1 [N] the forward force and tau_bar_2 [N m] the yaw torque.
//
// Wheel torque map (22); tau_r, tau_l [N m] are the right and left wheel torques, r [m] the
// wheel radius, R [m] the half track (centre to wheel). w > 0 is counter-clockwise, so a
// larger right torque turns left:
//   tau_bar_1 = (tau_r + tau_l) / r,       tau_bar_2 = R (tau_r - tau_l) / r,
//   tau_r = (r/2) (tau_bar_1 + tau_bar_2 / R),   tau_l = (r/2) (tau_bar_1 - tau_bar_2 / R).
#pragma once

#include <cmath>

#include "nhtrack/core/types.hpp"

namespace nhtrack {

struct RobotParams {
  real mass_kg = 10.0;               // M, true value (unknown to the adaptive controller)
  real yaw_inertia_kg_m2 = 5.0;      // I, true value
  real wheel_radius_m = 0.1;         // r
  real half_track_m = 0.25;          // R, centre to wheel
  real friction_v_n_s_per_m = 0.0;   // b_v >= 0, viscous force -b_v v
  real friction_w_n_m_s = 0.0;       // b_w >= 0, viscous torque -b_w w
  real com_offset_m = 0.0;           // d, centre of mass ahead of the axle (< 0: behind); 0 = C = 0

  // Throws InvalidInput (field names prefixed by `prefix`) unless M, I, r, R > 0 and finite,
  // b_v, b_w >= 0 and finite, d finite.
  void validate(const char* prefix = "robot") const;
};

struct WheelTorques {
  real right_n_m = 0.0;
  real left_n_m = 0.0;
};

// (22): generalized input (force [N], yaw torque [N m]) -> wheel torques.
WheelTorques wheel_torques_from_generalized(const RobotParams& p, const Vec2& tau_bar);
// (22) inverse: wheel torques -> generalized input.
Vec2 generalized_from_wheel_torques(const RobotParams& p, const WheelTorques& tau);

// Clamps each wheel torque to [-limit, limit] [N m]. Returns true if either was clamped; then
// tau_bar is replaced by the generalized input of the clamped torques. wheels receives the
// (possibly clamped) wheel torques.
bool saturate_wheels(const RobotParams& p, real limit_n_m, Vec2& tau_bar, WheelTorques& wheels);

// actuator.torque_resolution_n_m: tau rounded to the nearest multiple of the resolution [N m]
// (unchanged when the resolution is 0).
real quantise_torque(real tau_n_m, real resolution_n_m);
// Each wheel torque quantised, clamped again to [-limit, limit] [N m], and tau_bar [N, N m]
// made that of the quantised torques through (22).
void quantise_command(const RobotParams& p, real resolution_n_m, real limit_n_m,
                      WheelTorques& wheels, Vec2& tau_bar);

// (7a): pose rate for velocities x2.
inline Pose pose_rate(const Pose& q, const Velocity& x2) {
  return {x2.v * std::cos(q.theta), x2.v * std::sin(q.theta), x2.w};
}
// (7a) with sin theta and cos theta given.
inline Pose pose_rate(const Velocity& x2, real sin_theta, real cos_theta) {
  return {x2.v * cos_theta, x2.v * sin_theta, x2.w};
}

// (6): dx2/dt = Mbar^{-1} (tau_bar + tau_bar_d - C(x2) x2 - G(x2)); with d = 0 exactly the
// C = 0 arithmetic (no added zero terms).
Vec2 velocity_rate(const RobotParams& p, const Velocity& x2, const Vec2& tau_bar,
                   const Vec2& tau_bar_d);

}  // namespace nhtrack

