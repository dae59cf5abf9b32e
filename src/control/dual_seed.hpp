// Internal to src/control: the tracking error (9) for real or Dual, and the seeding of the
// duals with the true motion, so that a velocity law evaluated on them returns x2* and its
// exact rate along the true motion (docs/derivation.md section 5).
//
// The sines and cosines come from a SharedTrig (velocity_controller.hpp): computed once per
// evaluation by the caller, or here by heading_trig. sin theta_e and cos theta_e follow by the
// angle difference, with their rates d(sin theta_e)/dt = cos theta_e (w_r - w) and
// d(cos theta_e)/dt = -sin theta_e (w_r - w); no law calls sin or cos of theta_e itself.
#pragma once

#include <cmath>

#include "nhtrack/control/velocity_controller.hpp"
#include "nhtrack/core/dual.hpp"

namespace nhtrack::detail {

// the error (9) with the sine and cosine of theta_e
template <class T>
struct ErrorT {
  T x_e, y_e, theta_e;
  T sin_e, cos_e;
};

// sin and cos of the headings only (the laws that do not use t); those of theta_r from r when
// it has them
inline SharedTrig heading_trig(const Pose& q, const ReferenceSample& r) {
  SharedTrig tr;
  sincos_of(q.theta, tr.sin_theta, tr.cos_theta);
  if (r.has_trig) {
    tr.sin_theta_r = r.sin_theta;
    tr.cos_theta_r = r.cos_theta;
  } else {
    sincos_of(r.theta, tr.sin_theta_r, tr.cos_theta_r);
  }
  return tr;
}

// (9): x_e = c dx + s dy, y_e = -s dx + c dy, theta_e = theta_r - theta
inline ErrorT<real> error_t(const Pose& q, const ReferenceSample& r, const SharedTrig& tr) {
  const real s = tr.sin_theta, c = tr.cos_theta, sr = tr.sin_theta_r, cr = tr.cos_theta_r;
  const real dx = r.x - q.x, dy = r.y - q.y;
  return {c * dx + s * dy, -s * dx + c * dy, r.theta - q.theta, sr * c - cr * s, cr * c + sr * s};
}

// duals seeded with the true motion (7a), the reference motion (8) and dt/dt = 1
struct Seeded {
  Dual t, vr, wr;
  ErrorT<Dual> e;
};
inline Seeded seed(real t, const Pose& q, const Velocity& x2, const ReferenceSample& r,
                   const SharedTrig& tr) {
  const real s = tr.sin_theta, c = tr.cos_theta, sr = tr.sin_theta_r, cr = tr.cos_theta_r;
  const Dual ds(s, c * x2.w), dc(c, -s * x2.w);
  const Dual dx(r.x - q.x, r.v * cr - x2.v * c), dy(r.y - q.y, r.v * sr - x2.v * s);
  const Dual th_e(r.theta - q.theta, r.w - x2.w);
  const real se = sr * c - cr * s, ce = cr * c + sr * s;  // of theta_e, by angle difference
  return {Dual(t, 1.0), Dual(r.v, r.v_dot), Dual(r.w, r.w_dot),
          ErrorT<Dual>{dc * dx + ds * dy, dc * dy - ds * dx, th_e, Dual(se, ce * th_e.der),
                       Dual(ce, -se * th_e.der)}};
}
inline Seeded seed(real t, const Pose& q, const Velocity& x2, const ReferenceSample& r) {
  return seed(t, q, x2, r, heading_trig(q, r));
}

inline ErrorT<real> plain_error(const Pose& q, const ReferenceSample& r) {
  return error_t(q, r, heading_trig(q, r));
}

}  // namespace nhtrack::detail
