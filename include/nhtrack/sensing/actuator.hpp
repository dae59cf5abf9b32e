// Motors between the controller and the plant, per wheel (the `actuator:` section).
//
// The commanded wheel torque u [N m] (after actuator_limits) is
//   1. quantised: u_q = torque_resolution_n_m * round(u / torque_resolution_n_m) (0 = exact);
//   2. delayed by control.latency_s (the simulation loop holds a queue of commands);
//   3. lagged: T d tau_a/dt = u_q - tau_a, T = time_constant_s (0 = tau_a = u_q). Over an
//      interval h with u_q held this is exact:
//        tau_a(h) = u_q + (tau_a(0) - u_q) e^{-h/T},
//        mean over the interval = u_q + (tau_a(0) - u_q) (T/h)(1 - e^{-h/T});
//   4. opposed at the wheel by friction: viscous -b omega (b = viscous_friction_n_m_s), and
//      Coulomb friction of level c = coulomb_friction_n_m with stiction: a wheel at rest stays
//      at rest while the torque on it, beyond what the other wheel transmits, is below c.
//
// Coulomb friction with stiction on the ideal plant (a time-stepping scheme, as in physics
// engines): over a step h, the wheel speeds omega = (omega_R, omega_L) [rad/s] obey
//   omega+ = N (omega + h A tau + h a_d) + N A p,   N = (I + h b A)^{-1},
// with A = (1/r^2)[[1/M + R^2/I, 1/M - R^2/I], [1/M - R^2/I, 1/M + R^2/I]] the wheel-space
// inverse inertia, a_d the disturbance's wheel accelerations and p the friction impulses
// [N m s], |p_i| <= c h. Maximal dissipation makes p the minimiser of
//   1/2 p^T B p + p^T omega_free over the box,   B = N A (symmetric positive definite),
// whose KKT conditions are exactly Coulomb's law: omega+_i = 0 with |p_i| <= c h (stick), or
// p_i = -c h sign(omega+_i) (slip). coulomb_impulse() solves it exactly by enumerating the
// nine active sets. A wheel below breakaway keeps omega+ = 0 exactly: no creep, no chatter.
#pragma once

#include "nhtrack/core/types.hpp"

namespace nhtrack {

struct ActuatorSpec {
  double time_constant_s = 0.0;         // motor lag T [s]
  double coulomb_friction_n_m = 0.0;    // c per wheel [N m]
  double viscous_friction_n_m_s = 0.0;  // b per wheel [N m s]
  double torque_resolution_n_m = 0.0;   // command quantum [N m]
  // how the ideal plant solves Coulomb friction (src/sim/coulomb_plant.hpp): kEvents, the
  // plant integrator between located stick-slip events (`events`, the default), or the
  // first-order time-stepping below (`time_stepping`, the only solver before `events`)
  enum class FrictionSolver { kEvents, kTimeStepping } friction_solver = FrictionSolver::kEvents;
  // time step of the ideal plant's Coulomb time-stepping [s] (used only with Coulomb friction
  // and friction_solver time_stepping)
  double friction_step_s = 1e-4;

  bool is_ideal() const {
    return time_constant_s == 0.0 && coulomb_friction_n_m == 0.0 && viscous_friction_n_m_s == 0.0 &&
           torque_resolution_n_m == 0.0;
  }
  // Throws InvalidInput (fields under actuator.) unless every entry is finite and >= 0, the
  // lag at most 1 s and friction_step_s in (0, 0.01].
  void validate() const;
};
const char* to_string(ActuatorSpec::FrictionSolver s);  // events, time_stepping

// quantise_torque, quantise_command: nhtrack/model/robot.hpp (the controller's command path)

struct LagStep {
  double end = 0.0;   // tau_a at the end of the interval
  double mean = 0.0;  // its mean over the interval
};
LagStep lag_step(double applied, double command, double time_constant_s, double h);

// The friction impulses p (|p_i| <= limit) that minimise 1/2 p^T B p + p^T omega_free.
Vec2 coulomb_impulse(const Mat2& b, const Vec2& omega_free, double limit);

}  // namespace nhtrack
