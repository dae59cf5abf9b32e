// The closed loop as one ODE (paper Fig. 2): plant (7a)-(7b), velocity controller (14),
// adaptive torque controller (18)-(20), disturbance (Assumption 2).
//
// State s (13 entries, fixed size):
//   s[0..2]  = (x [m], y [m], theta [rad])           pose, theta continuous
//   s[3..4]  = (v [m/s], w [rad/s])                   true velocities
//   s[5..8]  = Theta_hat = (M, I, b_v, b_w) estimates  (entries beyond p stay 0)
//   s[9..12] = tau_m_hat                              internal-model estimate (q entries;
//                                                     beyond q they stay 0)
// The paper's q = 3 leaves s[12] unused: the error norm of the integrator then counts 12
// entries (norm_size), so that the unused slot does not change the step sizes.
// Right-hand side, dynamic mode:
//   d(x, y, theta)/dt = (v cos theta, v sin theta, w)
//   d(v, w)/dt        = Mbar^{-1} (tau_bar + tau_bar_d(t) - G(v, w))
//   dTheta_hat/dt, dtau_m_hat/dt from (19), (20)
// with tau_bar from (18) and x2*, dx2*/dt from the velocity controller at the current state.
// Kinematic mode: (v, w) = x2* + v_d(t) algebraically; s[3..11] have zero rate.
//
// The reference is evaluated with the formula of one piece (set_piece), so that an
// integrator step never mixes two pieces.
//
// Cost: one evaluation computes sin and cos of theta, theta_r and t once (SharedTrig) and
// shares them between the pose rate (7a), the velocity law (9), (13), (14) and the
// disturbance. The right-hand side does not compute the tracking error (9), which it does not
// need; observe() does, from the same shared values.
#pragma once

#include <array>
#include <cstddef>

#include "nhtrack/sim/scenario.hpp"

namespace nhtrack {

constexpr std::size_t kStateSize = 13;
using State = std::array<double, kStateSize>;

// Names of the state entries, for messages ("x", "y", "theta", "v", "w", "theta_hat[0]", ...).
const char* state_name(std::size_t i);

// What an evaluation at time t takes from t alone: the reference sample of the piece in use
// and sin t, cos t (SharedTrig::sin_t, cos_t). The simulator gives those it recorded at the
// same t in an earlier run (src/sim/grid_reference.hpp) to observe(), which then skips them.
struct TimeValues {
  ReferenceSample ref;
  double sin_t = 0.0, cos_t = 1.0;
};

// Everything the loop computes at one instant.
struct Observation {
  ReferenceSample ref;
  SharedTrig trig;       // sin, cos of theta, theta_r, t at this instant
  TrackingError error;   // continuous theta_e; not computed by rhs() (see with_error)
  Velocity x2;           // true (dynamic) or x2* + v_d (kinematic)
  VelocityCommand cmd;   // x2* and its rate
  TorqueOutput torque;   // zero in kinematic mode
  WheelTorques wheels;   // (22), after the actuator limits
  Vec2 tau_d = Vec2::Zero();
  bool saturated = false;  // a wheel torque was clamped
};

class ClosedLoop {
 public:
  explicit ClosedLoop(const Scenario& sc);  // validates the scenario

  State initial_state() const;
  // Entries the integrator's error norm counts: 12, or 13 with a 4-state internal model.
  std::size_t norm_size() const { return sc_.torque_controller.q() > 3 ? 13 : 12; }
  void set_piece(std::size_t k);
  std::size_t piece() const { return piece_; }

  // ODE right-hand side. Allocates nothing. If obs is given, it receives what was computed
  // (all but the tracking error; with_error() adds it).
  void rhs(const State& s, State& ds, double t, Observation* obs = nullptr) const;
  // Everything at (s, t) but the estimator rates (left zero). Without the disturbance, o.tau_d
  // is left zero too (the summary does not use it; a trace row does).
  Observation observe(const State& s, double t, bool with_disturbance = true) const;
  // The same, with the values at t given (computed at the same t and piece: bit for bit what
  // observe(s, t, with_disturbance) computes; nullptr: computed)
  Observation observe(const State& s, double t, bool with_disturbance, const TimeValues* at_t) const;
  // Fills o.error for the state s that o was computed at (no trigonometric call).
  static void with_error(const State& s, Observation& o) {
    o.error = tracking_error({s[0], s[1], s[2]}, o.ref, o.trig);
  }

  // Times where the velocity controller's formula changes with t alone (the hand-over's blend
  // start and end); the simulator restarts its integrator there as at a reference breakpoint.
  std::vector<double> controller_breakpoints() const;

  const Reference& reference() const { return reference_; }
  const Scenario& scenario() const { return sc_; }
  const AdaptiveTorqueController& torque_controller() const { return torque_; }
  const VelocityController& velocity_controller() const { return velocity_; }
  const Disturbance& disturbance() const { return disturbance_; }

 private:
  // for_rhs: with the estimator rates (19), (20), which an observation does not need
  // at_t: the values at t, if known (else computed)
  void evaluate(const State& s, double t, Observation& o, bool for_rhs, bool with_disturbance,
                const TimeValues* at_t = nullptr) const;

  Scenario sc_;
  Reference reference_;
  VelocityController velocity_;
  AdaptiveTorqueController torque_;
  Disturbance disturbance_;
  std::size_t piece_ = 0;
  // a hold piece has a constant heading: its sin and cos, computed once in set_piece
  bool hold_ = false;
  double hold_sin_ = 0.0, hold_cos_ = 1.0;
};

}  // namespace nhtrack
