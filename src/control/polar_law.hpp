// Internal to src/control: the polar parking law (header of velocity_controller.hpp and
// docs/derivation.md section 9) for real or Dual arguments, so that one evaluation on seeded
// duals gives x2* and its exact rate along the true motion.
#pragma once

#include <algorithm>
#include <cmath>

#include "dual_seed.hpp"
#include "nhtrack/control/velocity_controller.hpp"
#include "nhtrack/core/dual.hpp"

namespace nhtrack::detail {

// atan2 and hypot with their rates; the callers handle (0, 0) themselves
inline real atan2_of(real y, real x) { return std::atan2(y, x); }
inline Dual atan2_of(Dual y, Dual x) {
  const real r2 = x.val * x.val + y.val * y.val;
  return {std::atan2(y.val, x.val), (x.val * y.der - y.val * x.der) / r2};
}
inline real hypot_of(real x, real y) { return std::hypot(x, y); }
inline Dual hypot_of(Dual x, Dual y) {
  const real r = std::hypot(x.val, y.val);
  return {r, (x.val * x.der + y.val * y.der) / r};
}
// |(x, y)| at (0, 0): value 0, one-sided rate |(x', y')| along the motion
inline real hypot_at_origin(real, real) { return 0.0; }
inline Dual hypot_at_origin(Dual x, Dual y) { return {0.0, std::hypot(x.der, y.der)}; }

// wrap to (-pi, pi]; the rate is unchanged (a constant multiple of 2 pi is removed)
inline real wrapped(real a) { return wrap_angle(a); }
inline Dual wrapped(Dual a) { return {wrap_angle(a.val), a.der}; }

// sinc(z) = sin(z)/z, sinc(0) = 1; below |z| = 1e-3 its Taylor polynomial (error < 1e-19)
template <class T>
T sinc_of(T z) {
  if (std::abs(value_of(z)) < 1e-3) {
    const T z2 = z * z;
    return 1.0 - z2 * (1.0 / 6.0) + z2 * z2 * (1.0 / 120.0);
  }
  using std::sin;
  return sin(z) / z;
}

// 0 below 0, 1 above 1, u^3 (10 - 15 u + 6 u^2) between: C^2
template <class T>
T smoothstep5(T u) {
  if (value_of(u) <= 0.0) return T(0.0);
  if (value_of(u) >= 1.0) return T(1.0);
  return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
}

struct PolarGains {
  real k_rho, k_alpha, h;  // 1/s, 1/s, -
  real dir;                // +1 forward, -1 reverse, 0 auto: the side of the goal, sgn(x_e)
  real rho0;               // regularization length [m], 0 = none
  real phi_max = 0.0;      // > 0: the heading-bounded shuffle law instead [rad]
  real omega = 0.0;        // its stroke frequency 2 pi / shuffle_period_s [rad/s]
  real y_tol = 0.0;        // its lateral band left uncorrected [m] (lateral_tolerance_m)
};

template <class T>
T tanh_of(T z) {
  using std::exp;
  // tanh(z) = 1 - 2 / (1 + e^{2z}), with e^{2z} kept finite
  const real zc = std::clamp(value_of(z), -20.0, 20.0);
  if (zc != value_of(z)) return T(zc > 0.0 ? 1.0 : -1.0);
  return 1.0 - 2.0 / (1.0 + exp(2.0 * z));
}

// The heading-bounded shuffle law (velocity_controller.hpp, docs/derivation.md section 17).
// Goal frame: x_g = -(cos theta_e x_e + sin theta_e y_e), y_g = sin theta_e x_e - cos theta_e y_e
// [m] (the robot's position seen from the goal), psi = -wrap(theta_e) [rad] (its heading
// relative to the goal heading); side s = +1 in front of the goal (reverse in), -1 behind
// (forward in), auto: sgn(x_g). The smooth |y| = sqrt(y_g^2 + rho0^2) - rho0, the gate
// g = smoothstep5((|y| - y_tol) / rho0) (0 inside the band y_tol, 1 beyond y_tol + rho0, C^2),
// A = g |y| / tan phi_max [m]; the stroke target x_t = s A (1 - cos omega t) / 2 and
//   v* = -k_rho (x_g - x_t) + s A omega sin(omega t) / 2
//   psi_d = -phi_max g tanh(y_g / rho0) tanh(v* / (k_rho rho0)),   w* = k_alpha (psi_d - psi).
template <class T>
void shuffle_law(const PolarGains& g, const ErrorT<T>& e, T t, T& v, T& w) {
  const T x_g = -(e.cos_e * e.x_e + e.sin_e * e.y_e);
  const T y_g = e.sin_e * e.x_e - e.cos_e * e.y_e;
  const T psi = -wrapped(e.theta_e);
  const real s = g.dir > 0.0 ? -1.0 : g.dir < 0.0 ? 1.0 : (value_of(x_g) >= 0.0 ? 1.0 : -1.0);
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T y_abs = sqrt(y_g * y_g + g.rho0 * g.rho0) - g.rho0;
  const T gate = smoothstep5((y_abs - g.y_tol) * (1.0 / g.rho0));
  const T amp = gate * y_abs * (1.0 / std::tan(g.phi_max));
  const T x_t = s * amp * (0.5 * (1.0 - cos(g.omega * t)));
  v = -g.k_rho * (x_g - x_t) + s * amp * (0.5 * g.omega) * sin(g.omega * t);
  const T psi_d = -g.phi_max * gate * tanh_of(y_g * (1.0 / g.rho0)) *
                  tanh_of(v * (1.0 / (g.k_rho * g.rho0)));
  w = g.k_alpha * (psi_d - psi);
}

template <class T>
void polar_law(const PolarGains& g, const ErrorT<T>& e, T& v, T& w, PolarInternals* in) {
  // the goal in the (virtual) robot frame: turned by pi when reversing
  const real d = g.dir != 0.0 ? g.dir : (value_of(e.x_e) >= 0.0 ? 1.0 : -1.0);
  const T X = d * e.x_e, Y = d * e.y_e;
  T rho, alpha, theta_a;
  if (value_of(X) != 0.0 || value_of(Y) != 0.0) {
    rho = hypot_of(X, Y);
    alpha = atan2_of(Y, X);
    theta_a = wrapped(alpha - e.theta_e);
    if (g.rho0 > 0.0 && value_of(rho) < 2.0 * g.rho0) {
      // inside 2 rho0 the goal direction fades out (C^2): theta_a -> s theta_a and
      // alpha -> theta_e + s theta_a; inside rho0 only heading and x_e are regulated
      const T s = smoothstep5((rho - g.rho0) / g.rho0);
      theta_a = theta_a * s;
      alpha = wrapped(wrapped(e.theta_e) + theta_a);
    }
  } else {
    // on the goal: goal direction taken along the goal heading, held there
    rho = hypot_at_origin(X, Y);
    theta_a = T(0.0);
    alpha = wrapped(e.theta_e);
  }
  // d k_rho rho cos(alpha) with the unregularized alpha is d k_rho X = k_rho x_e: smooth
  v = g.k_rho * e.x_e;
  w = g.k_alpha * alpha + g.k_rho * sinc_of(2.0 * alpha) * (alpha + g.h * theta_a);
  if (in) *in = {value_of(rho), value_of(alpha), value_of(theta_a), d};
}

}  // namespace nhtrack::detail
