// Kinematic (velocity) controllers: given the true pose and velocities and a reference sample,
// compute the virtual control x2* = (v*, w*) and its exact time derivative along the TRUE
// motion (pose moving with the true v, w; reference moving by (8); h(t) and v_r, w_r with
// their own rates). The derivative is obtained by forward-mode dual numbers, never by finite
// differences.
//
// Tracking error in the robot frame (9), with dx = x_r - x, dy = y_r - y:
//   x_e = cos(theta) dx + sin(theta) dy,  y_e = -sin(theta) dx + cos(theta) dy,
//   theta_e = theta_r - theta (continuous, never wrapped inside a controller).
// Error dynamics (10) (NOTES item 1):
//   dx_e/dt = w y_e - v + v_r cos(theta_e),  dy_e/dt = -w x_e + v_r sin(theta_e),
//   dtheta_e/dt = w_r - w.
//
// Paper's controller, eqs. (11)-(14) with the corrections of NOTES items 2-6:
//   x0 = theta_e, x1 = y_e, x2 = -x_e                    (rad, m, m; mixed units, as printed)
//   Lambda = x0^2 + x1^2 + x2^2, s = sqrt(Lambda), D = 1 + s,
//   h = 1 + gamma cos(t - t0), dh/dt = -gamma sin(t - t0),
//   xbar0 = x0 + eps h x1 / D,
//   alpha = 1 - eps h x2 / D - eps h x1 x0 / (D^2 s),
//   beta  = eps [ (dh/dt x1 + h w_r x2 + h v_r sin x0) / D
//                 - h x1 (x1 v_r sin x0 - k0 x2^2) / (D^2 s) ],
//   v* = -k0 x2 + v_r cos x0                                   (14a)
//   w* = w_r + beta / alpha + k1 xbar0                          (14b)
// The two quotients by s are O(s) and are defined as 0 at s = 0. Along the kinematic loop,
// dxbar0/dt = (w_r - w) alpha + beta, hence dxbar0/dt = -k1 alpha xbar0 under (14b).
// |x2|/D < 1 and |x0 x1|/(D^2 s) <= 1/8, so alpha >= 1 - eps (1 + gamma) 9/8 > 0 whenever
// eps (1 + gamma) < 8/9; the parameters are validated against this sufficient condition.
// Units of the gains: k0 [1/s], k1 [1/s]; eps, gamma dimensionless; t0 [s].
//
// Kanayama et al. (1990):
//   v* = v_r cos(theta_e) + k_x x_e,   w* = w_r + v_r (k_y y_e + k_theta sin(theta_e)),
//   k_x [1/s], k_y [1/m^2], k_theta [1/m], all > 0. It needs v_r != 0 to converge; it cannot
//   regulate to a fixed pose.
//
// Polar parking law (Aicardi, Casalino, Bicchi, Balestrino, IEEE RAM 1995), docs/derivation.md
// section 9. The reference pose is the goal. With the direction d = +1 (forward) or -1 (reverse),
// the goal position seen from the robot, in the robot frame turned by pi when reversing, is
//   (X, Y) = d (x_e, y_e)                                                     [m]
//   rho = sqrt(X^2 + Y^2) [m],  alpha = atan2(Y, X) [rad],  theta_a = wrap(alpha - theta_e) [rad]
// (alpha: goal direction relative to the (virtual) heading; theta_a: goal direction relative to
// the goal heading; both in (-pi, pi]). The law is
//   v* = d k_rho rho cos(alpha) = d k_rho X = k_rho x_e   (the same for either d, and smooth)
//   w* = k_alpha alpha + k_rho sinc(2 alpha) (alpha + h theta_a),   sinc(z) = sin(z)/z, sinc(0) = 1
// with k_rho [1/s], k_alpha [1/s] > 0 and h > 0 dimensionless. For a goal at rest and v = v*,
// w = w*: drho/dt = -k_rho rho cos^2(alpha), dalpha/dt = -k_alpha alpha - k_rho h theta_a
// sinc(2 alpha), dtheta_a/dt = k_rho sin(alpha) cos(alpha), so V = 1/2 (rho^2 + alpha^2 +
// h theta_a^2) has dV/dt = -k_rho rho^2 cos^2(alpha) - k_alpha alpha^2, and the linearization at
// the goal has the pole -k_rho and the roots of s^2 + k_alpha s + k_rho^2 h: exponential
// convergence. bandwidth_rad_per_s = omega sets k_rho = omega, k_alpha = 4 omega, h = 4: rho
// decays at -omega, the angles at a real pole -2 omega, so that they settle before rho gets
// small (near rho = 0 the goal direction is ill-conditioned: a velocity error dv turns it at
// dv/rho).
// Direction: forward arrives moving forwards, reverse arrives moving backwards (it backs in);
// auto takes d = +1 when the goal is ahead (x_e >= 0) and d = -1 when it is behind. v* is the
// same on both sides; w* jumps across x_e = 0 (goal abeam), a surface that the kinematic loop
// leaves on both sides (at |alpha| = pi/2, sinc(2 alpha) = 0 and dalpha/dt = -k_alpha alpha).
// Regularization rho0 = regularization_m > 0: below 2 rho0 the goal direction fades out,
//   theta_a -> s theta_a,  alpha -> wrap(wrap(theta_e) + s theta_a),  s = S((rho - rho0)/rho0),
// S the C^2 smoothstep (0 below 0, 1 above 1, u^3 (10 - 15 u + 6 u^2) between). The law is
// exactly the one above for rho >= 2 rho0; for rho <= rho0 it is v* = k_rho x_e,
// w* = (k_alpha + k_rho sinc(2 theta_e)) wrap(theta_e): smooth, with no singularity and no
// direction jump; x_e and theta_e still converge exponentially, and y_e stays where it entered
// (|y_e| < rho0, practical stability: Brockett rules out a continuous static law that converges
// to the point). rho0 = 0 is the plain law, whose rate dx2*/dt grows like dv/rho at the goal.
// At rho = 0 exactly (a robot on the goal) the goal direction is undefined; the law takes
// theta_a = 0 there (alpha = wrap(theta_e)), so v* = 0 and the robot turns on the spot towards
// the goal heading; the rate of rho there is its one-sided rate |d(X, Y)/dt| and theta_a is held.
// No division by zero anywhere. The law regulates to the reference pose as it is now; it has no
// feedforward of v_r, w_r, but its rate includes the reference motion.
//
// Heading-bounded shuffle law (polar.max_heading_rad = phi_max > 0; docs/derivation.md
// section 17). In the goal frame, with the robot at (x_g, y_g) and heading psi = -wrap(theta_e)
// relative to the goal heading, and the goal at rest: dx_g/dt = v cos psi, dy_g/dt = v sin psi,
// dpsi/dt = w. Side s = +1 when the robot arrives from in front of the goal (reverse), -1 from
// behind (forward), auto: sgn(x_g). With the smooth |y| = sqrt(y_g^2 + rho0^2) - rho0 [m], the
// band y_tol = polar.lateral_tolerance_m [m] (default rho0), the C^2 gate
// g = smoothstep5((|y| - y_tol) / rho0) in [0, 1] (0 inside the band, 1 beyond y_tol + rho0),
// the stroke amplitude A = g |y| / tan(phi_max) [m] (the travel over which a heading of phi_max
// would remove the lateral error) and omega = 2 pi / shuffle_period_s [rad/s]:
//   x_t = s A (1 - cos omega t) / 2                                 (stroke target [m])
//   v*  = -k_rho (x_g - x_t) + s A omega sin(omega t) / 2           [m/s]
//   psi_d = -phi_max g tanh(y_g / rho0) tanh(v* / (k_rho rho0))      [rad]
//   w*  = k_alpha (psi_d - psi)                                      [rad/s]
// Along w = w*, dpsi/dt = k_alpha (psi_d - psi) with |psi_d| < phi_max, so |psi| <= phi_max is
// forward invariant and attracts at the rate k_alpha: the heading never leaves goal +- phi_max
// once inside (the kinematic loop). With psi = psi_d, d|y_g|/dt <= 0: the lateral error falls
// whenever the robot moves, and the stroke keeps it moving until |y| is inside the band; there
// g = 0, so v* = -k_rho x_g and w* = -k_alpha psi: x_g and the heading decay exponentially.
// A reverse-and-forward shuffle instead of a rotation. No Lyapunov proof; practical convergence
// to the band (section 17).
//
// Hand-over (final_approach: polar): the primary law (paper or Kanayama) until t_s = t_rest +
// delay, the polar law after t_s + T, and in between the C^2 blend
//   x2* = (1 - sigma) x2*_primary + sigma x2*_polar,   sigma = u^3 (10 - 15 u + 6 u^2),
//   u = (t - t_s) / T, and exactly dx2*/dt = (1 - sigma) dx2*_p/dt + sigma dx2*_q/dt
//   + dsigma/dt (x2*_q - x2*_p), dsigma/dt = 30 u^2 (1 - u)^2 / T.
// sigma depends on time only, so the hand-over cannot chatter; x2* and dx2*/dt are continuous.
#pragma once

#include <limits>
#include <string>
#include <variant>

#include "nhtrack/core/types.hpp"
#include "nhtrack/reference/reference.hpp"

namespace nhtrack {

// x2* and its exact time derivative along the true motion.
struct VelocityCommand {
  real v = 0.0, w = 0.0;          // v* [m/s], w* [rad/s]
  real v_dot = 0.0, w_dot = 0.0;  // dv*/dt [m/s^2], dw*/dt [rad/s^2]
};

struct TrackingError {
  real x_e = 0.0, y_e = 0.0, theta_e = 0.0;  // m, m, rad (continuous)
};

// sin and cos that several layers of one evaluation need, computed once (three sincos) and
// passed down: of the robot heading theta [rad], of the reference heading theta_r [rad], and of
// the time t [s] read as an angle [rad] (h(t) = 1 + gamma cos(t - t0) in (13), and the
// disturbance's e^{-t} sin t and sin(omega t), cos(omega t)). From them, without more calls:
//   sin theta_e = sin theta_r cos theta - cos theta_r sin theta,
//   cos theta_e = cos theta_r cos theta + sin theta_r sin theta      (theta_e = theta_r - theta),
//   sin(t - t0), cos(t - t0) by the same angle-difference formulas with sin t0, cos t0.
struct SharedTrig {
  real sin_theta = 0.0, cos_theta = 1.0;
  real sin_theta_r = 0.0, cos_theta_r = 1.0;
  real sin_t = 0.0, cos_t = 1.0;
};
// Those of theta_r are taken from r when it has them (r.has_trig).
SharedTrig shared_trig(double t, const Pose& q, const ReferenceSample& r);
// The same with sin t, cos t given (as shared_trig(t, ...) computes them: time_trig)
SharedTrig shared_trig(const Pose& q, const ReferenceSample& r, real sin_t, real cos_t);
// sin t and cos t as shared_trig computes them
void time_trig(double t, real& sin_t, real& cos_t);

// (9).
TrackingError tracking_error(const Pose& q, const ReferenceSample& r);
// (9) with sin theta, cos theta from tr (no trigonometric call).
TrackingError tracking_error(const Pose& q, const ReferenceSample& r, const SharedTrig& tr);

struct PaperControllerParams {
  real k0_per_s = 4.0;
  real k1_per_s = 4.0;
  real epsilon = 1.0 / 3.0;
  real gamma = 0.5;
  real t0_s = 0.0;
  // Bounded commands (beyond the paper; infinity = the paper's law): the feedback terms k0 x2
  // of (14a) and k1 xbar0 of (14b) pass through a soft clip, the identity for |u| <= lim/2 and
  // lim/2 (1 + tanh((|u| - lim/2)/(lim/2))) sgn u beyond (C^2, odd, slope in (0, 1]), and the
  // k0 x2^2 of beta becomes x2 clip(k0 x2) (it comes from dx2/dt). Then along the kinematic
  // loop d(x1^2 + x2^2)/2/dt = -x2 clip(k0 x2) + x1 v_r sin x0 and dxbar0/dt =
  // -alpha clip(k1 xbar0): the same argument as the paper's with a sector nonlinearity
  // (u clip(u) > 0 for u != 0) in place of the linear gains, so convergence from any start is
  // kept, and |v* - v_r cos x0| < lim_v, |w* - w_r - beta/alpha| < lim_w (docs/derivation.md
  // section 16). Near the reference (|k0 x2| <= lim_v / 2, |k1 xbar0| <= lim_w / 2) the law is
  // exactly the paper's.
  real max_feedback_speed_m_per_s = std::numeric_limits<real>::infinity();
  real max_feedback_turn_rate_rad_per_s = std::numeric_limits<real>::infinity();
  // Throws InvalidInput unless k0, k1 > 0, 0 < gamma < 1, eps > 0, eps (1 + gamma) < 8/9,
  // t0 finite, the feedback bounds > 0.
  void validate(const char* prefix = "velocity_controller") const;
};

// Values inside (13)-(14) at one instant, for tests and diagnostics.
struct PaperInternals {
  real x0 = 0.0, x1 = 0.0, x2 = 0.0;
  real lambda = 0.0, h = 0.0, xbar0 = 0.0, alpha = 0.0, beta = 0.0;
};

class PaperVelocityController {
 public:
  explicit PaperVelocityController(const PaperControllerParams& p);
  const PaperControllerParams& params() const { return p_; }

  void compute(real t, const Pose& q, const Velocity& x2, const ReferenceSample& r,
               VelocityCommand& out) const;
  // the same with the shared sines and cosines of (t, q, r) (shared_trig)
  void compute(real t, const Pose& q, const Velocity& x2, const ReferenceSample& r,
               const SharedTrig& tr, VelocityCommand& out) const;
  Velocity command(real t, const Pose& q, const ReferenceSample& r) const;
  Velocity command(real t, const Pose& q, const ReferenceSample& r, const SharedTrig& tr) const;
  PaperInternals internals(real t, const Pose& q, const ReferenceSample& r) const;

 private:
  PaperControllerParams p_;
  real sin_t0_ = 0.0, cos_t0_ = 1.0;
};

struct KanayamaControllerParams {
  real kx_per_s = 10.0;
  real ky_per_m2 = 64.0;
  real ktheta_per_m = 16.0;
  void validate(const char* prefix = "velocity_controller") const;
};

class KanayamaVelocityController {
 public:
  explicit KanayamaVelocityController(const KanayamaControllerParams& p);
  const KanayamaControllerParams& params() const { return p_; }

  void compute(real t, const Pose& q, const Velocity& x2, const ReferenceSample& r,
               VelocityCommand& out) const;
  void compute(real t, const Pose& q, const Velocity& x2, const ReferenceSample& r,
               const SharedTrig& tr, VelocityCommand& out) const;
  Velocity command(real t, const Pose& q, const ReferenceSample& r) const;
  Velocity command(real t, const Pose& q, const ReferenceSample& r, const SharedTrig& tr) const;

 private:
  KanayamaControllerParams p_;
};

// Approach direction of the polar law: always forward, always reverse, or auto: forward when
// the goal is ahead of the robot (x_e >= 0), reverse when it is behind (it backs in).
enum class ApproachDirection { kForward, kReverse, kAuto };
const char* to_string(ApproachDirection d);  // forward, reverse, auto

struct PolarControllerParams {
  // > 0: the gains come from this one number (k_rho = w, k_alpha = 4 w, h = 4); 0: the three
  // gains below are used.
  // defaults: the measured choice of scripts/make_parking.py (= bandwidth 0.3, rho0 = 1 cm)
  real bandwidth_rad_per_s = 0.0;
  real k_rho_per_s = 0.3;
  real k_alpha_per_s = 1.2;
  real h = 4.0;
  real regularization_m = 0.01;  // rho0 [m] >= 0; 0 = the plain law
  ApproachDirection direction = ApproachDirection::kAuto;
  // > 0: the heading-bounded shuffle law replaces the polar law (phi_max [rad], < pi/2; needs
  // rho0 > 0); k_rho is then its stroke gain and k_alpha its heading gain. 0 = off.
  real max_heading_rad = 0.0;
  real shuffle_period_s = 8.0;  // stroke period 2 pi / omega [s], > 0
  // the shuffle's lateral band y_tol [m] >= 0: lateral error below it is left, and the strokes
  // fade in over the next rho0; < 0 (the default) = regularization_m
  real lateral_tolerance_m = -1.0;
  real band_m() const {
    return lateral_tolerance_m >= 0.0 ? lateral_tolerance_m : regularization_m;
  }

  real gain_rho_per_s() const {
    return bandwidth_rad_per_s > 0.0 ? bandwidth_rad_per_s : k_rho_per_s;
  }
  real gain_alpha_per_s() const {
    return bandwidth_rad_per_s > 0.0 ? 4.0 * bandwidth_rad_per_s : k_alpha_per_s;
  }
  real gain_h() const { return bandwidth_rad_per_s > 0.0 ? 4.0 : h; }
  // Throws InvalidInput unless the bandwidth is 0 or finite and > 0, and the gains are finite
  // and > 0.
  void validate(const std::string& prefix = "velocity_controller.polar") const;
};

// Values inside the polar law at one instant, for tests and diagnostics.
struct PolarInternals {
  real rho = 0.0, alpha = 0.0, theta_a = 0.0;
  real direction = 1.0;  // +1 forward, -1 reverse
};

class PolarVelocityController {
 public:
  explicit PolarVelocityController(const PolarControllerParams& p);
  const PolarControllerParams& params() const { return p_; }

  void compute(real t, const Pose& q, const Velocity& x2, const ReferenceSample& r,
               VelocityCommand& out) const;
  void compute(real t, const Pose& q, const Velocity& x2, const ReferenceSample& r,
               const SharedTrig& tr, VelocityCommand& out) const;
  Velocity command(real t, const Pose& q, const ReferenceSample& r) const;
  Velocity command(real t, const Pose& q, const ReferenceSample& r, const SharedTrig& tr) const;
  PolarInternals internals(const Pose& q, const ReferenceSample& r) const;

 private:
  PolarControllerParams p_;
};

struct HandoverParams {
  real delay_s = 0.0;  // t_s = t_rest + delay_s [s], >= 0
  real blend_s = 2.0;  // T [s], > 0
  void validate(const std::string& prefix = "velocity_controller.handover") const;
};

// sigma and dsigma/dt [1/s] of the hand-over blend at time t [s].
struct BlendWeight {
  real sigma = 0.0, sigma_dot = 0.0;
};
BlendWeight handover_weight(real t, real start_s, real blend_s);

using PrimaryVelocityController = std::variant<PaperVelocityController, KanayamaVelocityController>;

class HandoverVelocityController {
 public:
  // rest_time_s must be finite; the blend runs on [rest_time_s + delay_s, ... + blend_s].
  HandoverVelocityController(PrimaryVelocityController primary, PolarVelocityController polar,
                             real rest_time_s, const HandoverParams& p);
  const PrimaryVelocityController& primary() const { return primary_; }
  const PolarVelocityController& polar() const { return polar_; }
  real start_s() const { return start_s_; }
  real end_s() const { return start_s_ + blend_s_; }
  real blend_s() const { return blend_s_; }

  void compute(real t, const Pose& q, const Velocity& x2, const ReferenceSample& r,
               VelocityCommand& out) const;
  void compute(real t, const Pose& q, const Velocity& x2, const ReferenceSample& r,
               const SharedTrig& tr, VelocityCommand& out) const;
  Velocity command(real t, const Pose& q, const ReferenceSample& r) const;
  Velocity command(real t, const Pose& q, const ReferenceSample& r, const SharedTrig& tr) const;

 private:
  PrimaryVelocityController primary_;
  PolarVelocityController polar_;
  real start_s_;
  real blend_s_;
};

// A velocity controller is a small value type; dispatch is by std::visit.
using VelocityController = std::variant<PaperVelocityController, KanayamaVelocityController,
                                        PolarVelocityController, HandoverVelocityController>;

inline void compute(const VelocityController& c, real t, const Pose& q, const Velocity& x2,
                    const ReferenceSample& r, VelocityCommand& out) {
  std::visit([&](const auto& k) { k.compute(t, q, x2, r, out); }, c);
}
inline Velocity command(const VelocityController& c, real t, const Pose& q,
                        const ReferenceSample& r) {
  return std::visit([&](const auto& k) { return k.command(t, q, r); }, c);
}
// With the shared sines and cosines; a controller without such an overload computes its own.
inline void compute(const VelocityController& c, real t, const Pose& q, const Velocity& x2,
                    const ReferenceSample& r, const SharedTrig& tr, VelocityCommand& out) {
  std::visit(
      [&](const auto& k) {
        if constexpr (requires { k.compute(t, q, x2, r, tr, out); })
          k.compute(t, q, x2, r, tr, out);
        else
          k.compute(t, q, x2, r, out);
      },
      c);
}
inline Velocity command(const VelocityController& c, real t, const Pose& q,
                        const ReferenceSample& r, const SharedTrig& tr) {
  return std::visit(
      [&](const auto& k) {
        if constexpr (requires { k.command(t, q, r, tr); })
          return k.command(t, q, r, tr);
        else
          return k.command(t, q, r);
      },
      c);
}

}  // namespace nhtrack
