// Forward-mode dual numbers for exact first time derivatives.
//
// A Dual holds a value a and a derivative a' = da/dt. Arithmetic follows the chain rule, so
// evaluating a smooth expression f on duals seeded with (x, dx/dt) yields (f, df/dt) exactly
// (to rounding), with no step size. The velocity controllers use it for d(x2*)/dt along the
// true motion; references use it for dv_r/dt and dw_r/dt.
#pragma once

#include <cmath>

#include "nhtrack/core/types.hpp"

namespace nhtrack {

struct Dual {
  real val = 0.0;
  real der = 0.0;

  constexpr Dual() = default;
  constexpr Dual(real v) : val(v), der(0.0) {}  // NOLINT: constants promote implicitly
  constexpr Dual(real v, real d) : val(v), der(d) {}
};

inline constexpr Dual operator+(Dual a, Dual b) { return {a.val + b.val, a.der + b.der}; }
inline constexpr Dual operator-(Dual a, Dual b) { return {a.val - b.val, a.der - b.der}; }
inline constexpr Dual operator-(Dual a) { return {-a.val, -a.der}; }
inline constexpr Dual operator*(Dual a, Dual b) {
  return {a.val * b.val, a.der * b.val + a.val * b.der};
}
// one division: (a/b)' = (a' - (a/b) b') / b, with 1/b computed once
inline constexpr Dual operator/(Dual a, Dual b) {
  const real r = 1.0 / b.val;
  const real q = a.val * r;
  return {q, (a.der - q * b.der) * r};
}
inline Dual& operator+=(Dual& a, Dual b) { return a = a + b; }
inline Dual& operator-=(Dual& a, Dual b) { return a = a - b; }
inline Dual& operator*=(Dual& a, Dual b) { return a = a * b; }

inline Dual sin(Dual a) { return {std::sin(a.val), std::cos(a.val) * a.der}; }
inline Dual cos(Dual a) { return {std::cos(a.val), -std::sin(a.val) * a.der}; }
inline Dual exp(Dual a) {
  const real e = std::exp(a.val);
  return {e, e * a.der};
}
// sqrt is not differentiable at 0; callers must handle a.val == 0 themselves.
inline Dual sqrt(Dual a) {
  const real r = std::sqrt(a.val);
  return {r, a.der / (2.0 * r)};
}
inline Dual atan(Dual a) { return {std::atan(a.val), a.der / (1.0 + a.val * a.val)}; }

// sin and cos of one argument, sharing the work (one glibc sincos call)
// GNU sincos (one call for both) with glibc in double; sin and cos elsewhere (newlib, and
// the float build)
inline void sincos_of(real a, real& s, real& c) {
#if defined(__GLIBC__) && !defined(NHTRACK_FLOAT)
  ::sincos(a, &s, &c);
#else
  s = std::sin(a);
  c = std::cos(a);
#endif
}
inline void sincos_of(Dual a, Dual& s, Dual& c) {
  real sv, cv;
  sincos_of(a.val, sv, cv);
  s = {sv, cv * a.der};
  c = {cv, -sv * a.der};
}

inline real value_of(real a) { return a; }
inline real value_of(Dual a) { return a.val; }

}  // namespace nhtrack
