// The settings derived from what the controller may know (`auto` in a scenario;
// AdaptiveTorqueParams::with_derived; docs/robustness.md "your own robot"): the nominal mass
// and inertia M_n [kg], I_n [kg m^2] (or theta_hat0's M and I when not given), the geometry
// r, R [m], the wheel torque limit L [N m] and the control rate f [Hz]. Never the plant's
// robot.mass_kg or yaw_inertia_kg_m2.
//
// The regressor's column scales at full torque, s_i [units of Y_i] (also the estimator's,
// estimator.hpp, there weighted by N):
//   M    a0     = 2 L / (r M_n)       [m/s^2]    (10 m/s^2 without a finite limit)
//   I    alpha0 = 2 L R / (r I_n)     [rad/s^2]  (10 rad/s^2 without a finite limit)
//   wheel_friction   c: 2 / r [1/m] (both smooth signs 1),   d: 2 v / r^2 at v = 1 m/s
//   model_friction   b_v: v = 1 m/s,                          b_w: w = 1 rad/s
//
// gamma: auto. Linearised, the error channel of parameter i is m_i de/dt = -K e - Y_i theta_i,
// dtheta_i/dt = Gamma_i^{-1} Y_i e, an oscillator of natural frequency sqrt(Y_i^2 / (Gamma_i m_i))
// (m_i = M_n in the force row: M, c, d, b_v; I_n in the torque row: I, b_w). Gamma is the
// diagonal that puts every parameter at omega_a = adaptation_frequency_rad_per_s (default
// 3 rad/s) at its full-torque scale:
//   Gamma_i = s_i^2 / (omega_a^2 m_i)     [N s^2/kg^2 ... : the units of Y_i^2 s^2 / kg]
// (field_circle's hand-tuned [1, 1, 4, 400] is this at omega_a = 2.9 rad/s, but for I: 2).
//
// robust.excitation_threshold: auto. The gate opens above 0.5 % of full torque:
//   a_v = 0.005 a0 [m/s^2],   a_w = 0.005 alpha0 [rad/s^2]
// (field_circle's 0.05, 0.05 without a limit).
//
// robust.regressor_velocity_time_constant_s: auto. A few periods, at least 20 ms:
//   T = max(2 / f, 0.02 s)   [s]   (needs the sampled-data loop, f > 0)
#pragma once

#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/control/estimator.hpp"

namespace nhtrack {

constexpr real kDefaultAdaptationFrequencyRadPerS = 3.0;
constexpr real kGateFractionOfFullTorque = 0.005;

// full_torque_scales (estimator.hpp) gives a0, alpha0 and s_i^2.

}  // namespace nhtrack
