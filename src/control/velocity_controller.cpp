#include "nhtrack/control/velocity_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "dual_seed.hpp"
#include "polar_law.hpp"
#include "nhtrack/core/dual.hpp"
#include "nhtrack/core/error.hpp"

namespace nhtrack {
namespace {

using detail::ErrorT;
using detail::error_t;
using detail::heading_trig;
using detail::seed;
using detail::Seeded;

// limit at s = 0 of x1 x0 / s along the motion: value 0, one-sided rate d0 d1 / |d|
inline real q1_at_origin(real, real, real) { return 0.0; }
inline Dual q1_at_origin(Dual x0, Dual x1, Dual x2) {
  const real n = std::sqrt(x0.der * x0.der + x1.der * x1.der + x2.der * x2.der);
  return {0.0, n > 0.0 ? x0.der * x1.der / n : 0.0};
}

// The soft clip of a feedback term u to (-lim, lim): the identity for |u| <= lim / 2, then
// lim/2 + lim/2 tanh((|u| - lim/2) / (lim/2)) with the sign of u (C^2; slope in (0, 1]).
// lim = infinity: the identity.
inline real clip_value(real u, real lim, real& slope) {
  slope = 1.0;
  if (!(std::abs(u) > 0.5 * lim)) return u;
  const real b = 0.5 * lim, th = std::tanh((std::abs(u) - b) / b);
  slope = 1.0 - th * th;
  return std::copysign(b + b * th, u);
}
inline real soft_clip(real u, real lim) {
  real slope;
  return clip_value(u, lim, slope);
}
inline Dual soft_clip(Dual u, real lim) {
  real slope;
  const real v = clip_value(u.val, lim, slope);
  return {v, slope * u.der};
}

// sin_t, cos_t: of t - t0
template <class T>
void paper_law(const PaperControllerParams& p, T sin_t, T cos_t, const ErrorT<T>& e, T vr, T wr,
               T& v, T& w, PaperInternals* in) {
  using std::sqrt;
  const real eps = p.epsilon, k0 = p.k0_per_s, k1 = p.k1_per_s;
  // (11)
  const T x0 = e.theta_e, x1 = e.y_e, x2 = -e.x_e;
  // (13)
  const T lambda = x0 * x0 + x1 * x1 + x2 * x2;
  const T sin_x0 = e.sin_e, cos_x0 = e.cos_e;
  const T h = 1.0 + p.gamma * cos_t;
  const T hdot = -p.gamma * sin_t;
  // the speed feedback k0 x2, soft-clipped to max_feedback_speed_m_per_s (the identity when
  // unbounded); it enters q2 through dx2/dt = -u2 - w x1, so that (14b) still gives
  // dxbar0/dt = -alpha k1 xbar0 (or the clipped k1 xbar0)
  const T u2 = soft_clip(k0 * x2, p.max_feedback_speed_m_per_s);
  T s, q1, q2;  // q1 = x1 x0 / s, q2 = x1 (x1 v_r sin x0 - x2 u2) / s
  if (value_of(lambda) > 0.0) {
    s = sqrt(lambda);
    q1 = x1 * x0 / s;
    q2 = x1 * (x1 * vr * sin_x0 - x2 * u2) / s;
  } else {
    // both quotients are O(s); q2 is O(s^2) so its rate vanishes too
    s = T(0.0);
    q1 = q1_at_origin(x0, x1, x2);
    q2 = T(0.0);
  }
  const T inv_d = 1.0 / (1.0 + s);
  const T eh = eps * h;
  const T xbar0 = x0 + eh * x1 * inv_d;
  // (14b) with NOTES item 4
  const T alpha = 1.0 - eh * inv_d * (x2 + q1 * inv_d);
  const T beta = eps * inv_d * ((hdot * x1 + h * (wr * x2 + vr * sin_x0)) - h * q2 * inv_d);
  v = -u2 + vr * cos_x0;
  w = wr + beta / alpha + soft_clip(k1 * xbar0, p.max_feedback_turn_rate_rad_per_s);
  if (in) {
    *in = {value_of(x0),    value_of(x1),    value_of(x2),     value_of(lambda),
           value_of(h),     value_of(xbar0), value_of(alpha),  value_of(beta)};
  }
}

template <class T>
void kanayama_law(const KanayamaControllerParams& p, const ErrorT<T>& e, T vr, T wr, T& v,
                  T& w) {
  const T s = e.sin_e, c = e.cos_e;
  v = vr * c + p.kx_per_s * e.x_e;
  w = wr + vr * (p.ky_per_m2 * e.y_e + p.ktheta_per_m * s);
}

void check(bool ok, const char* prefix, const char* name, real v, const char* rule) {
  if (!ok) NHTRACK_THROW(InvalidInput(std::string(prefix) + "." + name, format_number(v), rule));
}

}  // namespace

void time_trig(double t, real& sin_t, real& cos_t) {
#if defined(NHTRACK_FLOAT)
  // t reduced in double first (float(t) alone is off by up to 2.4e-4 rad at t = 1 h); the
  // constant is a long double literal, since -fsingle-precision-constant makes plain ones float
  constexpr double kTwoPi = static_cast<double>(6.28318530717958647692528676655900577L);
  sincos_of(static_cast<real>(t - kTwoPi * std::floor(t / kTwoPi)), sin_t, cos_t);
#else
  sincos_of(t, sin_t, cos_t);
#endif
}

SharedTrig shared_trig(double t, const Pose& q, const ReferenceSample& r) {
  SharedTrig tr = heading_trig(q, r);
  time_trig(t, tr.sin_t, tr.cos_t);
  return tr;
}

SharedTrig shared_trig(const Pose& q, const ReferenceSample& r, real sin_t, real cos_t) {
  SharedTrig tr = heading_trig(q, r);
  tr.sin_t = sin_t;
  tr.cos_t = cos_t;
  return tr;
}

TrackingError tracking_error(const Pose& q, const ReferenceSample& r, const SharedTrig& tr) {
  const real dx = r.x - q.x, dy = r.y - q.y;
  return {tr.cos_theta * dx + tr.sin_theta * dy, -tr.sin_theta * dx + tr.cos_theta * dy,
          r.theta - q.theta};
}

TrackingError tracking_error(const Pose& q, const ReferenceSample& r) {
  SharedTrig tr;
  sincos_of(q.theta, tr.sin_theta, tr.cos_theta);
  return tracking_error(q, r, tr);
}

void PaperControllerParams::validate(const char* prefix) const {
  check(std::isfinite(k0_per_s) && k0_per_s > 0.0, prefix, "k0_per_s", k0_per_s,
        "must be finite and > 0");
  check(std::isfinite(k1_per_s) && k1_per_s > 0.0, prefix, "k1_per_s", k1_per_s,
        "must be finite and > 0");
  check(std::isfinite(gamma) && gamma > 0.0 && gamma < 1.0, prefix, "gamma", gamma,
        "must satisfy 0 < gamma < 1");
  check(std::isfinite(epsilon) && epsilon > 0.0, prefix, "epsilon", epsilon,
        "must be finite and > 0");
  if (!(epsilon * (1.0 + gamma) < 8.0 / 9.0)) {
    NHTRACK_THROW(InvalidInput(std::string(prefix) + ".epsilon", format_number(epsilon),
                       "epsilon * (1 + gamma) = " + format_number(epsilon * (1.0 + gamma)) +
                           " must be < 8/9 so that alpha stays > 0"));
  }
  check(std::isfinite(t0_s), prefix, "t0_s", t0_s, "must be finite");
  check(max_feedback_speed_m_per_s > 0.0, prefix, "max_feedback_speed_m_per_s",
        max_feedback_speed_m_per_s, "must be > 0 (or absent: unbounded)");
  check(max_feedback_turn_rate_rad_per_s > 0.0, prefix, "max_feedback_turn_rate_rad_per_s",
        max_feedback_turn_rate_rad_per_s, "must be > 0 (or absent: unbounded)");
}

PaperVelocityController::PaperVelocityController(const PaperControllerParams& p) : p_(p) {
  p_.validate();
  sincos_of(p_.t0_s, sin_t0_, cos_t0_);
}

namespace {
// sin(t - t0), cos(t - t0) from sin t, cos t by the angle-difference formulas
inline void shifted(const SharedTrig& tr, real s0, real c0, real& s, real& c) {
  s = tr.sin_t * c0 - tr.cos_t * s0;
  c = tr.cos_t * c0 + tr.sin_t * s0;
}
}  // namespace

void PaperVelocityController::compute(real t, const Pose& q, const Velocity& x2,
                                      const ReferenceSample& r, VelocityCommand& out) const {
  compute(t, q, x2, r, shared_trig(t, q, r), out);
}

void PaperVelocityController::compute(real t, const Pose& q, const Velocity& x2,
                                      const ReferenceSample& r, const SharedTrig& tr,
                                      VelocityCommand& out) const {
  const Seeded d = seed(t, q, x2, r, tr);
  real st, ct;
  shifted(tr, sin_t0_, cos_t0_, st, ct);
  Dual v, w;
  // d(t - t0)/dt = 1
  paper_law(p_, Dual(st, ct), Dual(ct, -st), d.e, d.vr, d.wr, v, w, nullptr);
  out = {v.val, w.val, v.der, w.der};
}

Velocity PaperVelocityController::command(real t, const Pose& q,
                                          const ReferenceSample& r) const {
  return command(t, q, r, shared_trig(t, q, r));
}

Velocity PaperVelocityController::command(real, const Pose& q, const ReferenceSample& r,
                                          const SharedTrig& tr) const {
  real st, ct;
  shifted(tr, sin_t0_, cos_t0_, st, ct);
  Velocity out;
  paper_law(p_, st, ct, error_t(q, r, tr), r.v, r.w, out.v, out.w, nullptr);
  return out;
}

PaperInternals PaperVelocityController::internals(real t, const Pose& q,
                                                  const ReferenceSample& r) const {
  const SharedTrig tr = shared_trig(t, q, r);
  real st, ct;
  shifted(tr, sin_t0_, cos_t0_, st, ct);
  real v = 0.0, w = 0.0;
  PaperInternals in;
  paper_law(p_, st, ct, error_t(q, r, tr), r.v, r.w, v, w, &in);
  return in;
}

void KanayamaControllerParams::validate(const char* prefix) const {
  check(std::isfinite(kx_per_s) && kx_per_s > 0.0, prefix, "kx_per_s", kx_per_s,
        "must be finite and > 0");
  check(std::isfinite(ky_per_m2) && ky_per_m2 > 0.0, prefix, "ky_per_m2", ky_per_m2,
        "must be finite and > 0");
  check(std::isfinite(ktheta_per_m) && ktheta_per_m > 0.0, prefix, "ktheta_per_m", ktheta_per_m,
        "must be finite and > 0");
}

KanayamaVelocityController::KanayamaVelocityController(const KanayamaControllerParams& p)
    : p_(p) {
  p_.validate();
}

void KanayamaVelocityController::compute(real t, const Pose& q, const Velocity& x2,
                                         const ReferenceSample& r, VelocityCommand& out) const {
  compute(t, q, x2, r, heading_trig(q, r), out);
}

void KanayamaVelocityController::compute(real, const Pose& q, const Velocity& x2,
                                         const ReferenceSample& r, const SharedTrig& tr,
                                         VelocityCommand& out) const {
  const Seeded d = seed(0.0, q, x2, r, tr);
  Dual v, w;
  kanayama_law(p_, d.e, d.vr, d.wr, v, w);
  out = {v.val, w.val, v.der, w.der};
}

Velocity KanayamaVelocityController::command(real t, const Pose& q,
                                             const ReferenceSample& r) const {
  return command(t, q, r, heading_trig(q, r));
}

Velocity KanayamaVelocityController::command(real, const Pose& q, const ReferenceSample& r,
                                             const SharedTrig& tr) const {
  Velocity out;
  kanayama_law(p_, error_t(q, r, tr), r.v, r.w, out.v, out.w);
  return out;
}

// --- polar parking law ---------------------------------------------------------------------

const char* to_string(ApproachDirection d) {
  switch (d) {
    case ApproachDirection::kForward:
      return "forward";
    case ApproachDirection::kReverse:
      return "reverse";
    case ApproachDirection::kAuto:
      return "auto";
  }
  return "?";
}

void PolarControllerParams::validate(const std::string& prefix) const {
  const char* pf = prefix.c_str();
  check(std::isfinite(bandwidth_rad_per_s) && bandwidth_rad_per_s >= 0.0, pf,
        "bandwidth_rad_per_s", bandwidth_rad_per_s,
        "must be finite and > 0 (or absent: the three gains are used)");
  check(std::isfinite(regularization_m) && regularization_m >= 0.0, pf, "regularization_m",
        regularization_m, "must be finite and >= 0");
  check(std::isfinite(max_heading_rad) && max_heading_rad >= 0.0 && max_heading_rad < kPi / 2,
        pf, "max_heading_rad", max_heading_rad, "must be in [0, pi/2) (0 = off)");
  check(std::isfinite(shuffle_period_s) && shuffle_period_s > 0.0, pf, "shuffle_period_s",
        shuffle_period_s, "must be finite and > 0");
  // < 0 is the default's marker only (the band is then regularization_m)
  check(std::isfinite(lateral_tolerance_m) &&
            (lateral_tolerance_m >= 0.0 || lateral_tolerance_m == -1.0),
        pf, "lateral_tolerance_m", lateral_tolerance_m, "must be finite and >= 0");
  if (max_heading_rad > 0.0)
    check(regularization_m > 0.0, pf, "regularization_m", regularization_m,
          "must be > 0 with max_heading_rad (the shuffle law's lateral scale)");
  if (bandwidth_rad_per_s > 0.0) return;  // the gains below are not used
  check(std::isfinite(k_rho_per_s) && k_rho_per_s > 0.0, pf, "k_rho_per_s", k_rho_per_s,
        "must be finite and > 0");
  check(std::isfinite(k_alpha_per_s) && k_alpha_per_s > 0.0, pf, "k_alpha_per_s", k_alpha_per_s,
        "must be finite and > 0");
  check(std::isfinite(h) && h > 0.0, pf, "h", h, "must be finite and > 0");
}

namespace {
detail::PolarGains gains_of(const PolarControllerParams& p, ApproachDirection d) {
  const real dir = d == ApproachDirection::kForward   ? 1.0
                     : d == ApproachDirection::kReverse ? -1.0
                                                        : 0.0;
  return {p.gain_rho_per_s(), p.gain_alpha_per_s(), p.gain_h(), dir, p.regularization_m,
          p.max_heading_rad, 2.0 * kPi / p.shuffle_period_s, p.band_m()};
}
}  // namespace

PolarVelocityController::PolarVelocityController(const PolarControllerParams& p) : p_(p) {
  p_.validate();
}

void PolarVelocityController::compute(real t, const Pose& q, const Velocity& x2,
                                      const ReferenceSample& r, VelocityCommand& out) const {
  compute(t, q, x2, r, heading_trig(q, r), out);
}

void PolarVelocityController::compute(real t, const Pose& q, const Velocity& x2,
                                      const ReferenceSample& r, const SharedTrig& tr,
                                      VelocityCommand& out) const {
  const Seeded d = seed(t, q, x2, r, tr);
  Dual v, w;
  const detail::PolarGains g = gains_of(p_, p_.direction);
  if (g.phi_max > 0.0) detail::shuffle_law(g, d.e, d.t, v, w);
  else detail::polar_law(g, d.e, v, w, nullptr);
  out = {v.val, w.val, v.der, w.der};
}

Velocity PolarVelocityController::command(real t, const Pose& q, const ReferenceSample& r) const {
  return command(t, q, r, heading_trig(q, r));
}

Velocity PolarVelocityController::command(real t, const Pose& q, const ReferenceSample& r,
                                          const SharedTrig& tr) const {
  Velocity out;
  const detail::PolarGains g = gains_of(p_, p_.direction);
  if (g.phi_max > 0.0) detail::shuffle_law(g, error_t(q, r, tr), t, out.v, out.w);
  else detail::polar_law(g, error_t(q, r, tr), out.v, out.w, nullptr);
  return out;
}

PolarInternals PolarVelocityController::internals(const Pose& q, const ReferenceSample& r) const {
  real v = 0.0, w = 0.0;
  PolarInternals in;
  detail::polar_law(gains_of(p_, p_.direction), detail::plain_error(q, r), v, w, &in);
  return in;
}

// --- hand-over ------------------------------------------------------------------------------

void HandoverParams::validate(const std::string& prefix) const {
  const char* pf = prefix.c_str();
  check(std::isfinite(delay_s) && delay_s >= 0.0, pf, "delay_s", delay_s,
        "must be finite and >= 0");
  check(std::isfinite(blend_s) && blend_s > 0.0, pf, "blend_s", blend_s,
        "must be finite and > 0");
}

BlendWeight handover_weight(real t, real start_s, real blend_s) {
  if (t <= start_s) return {0.0, 0.0};
  const real u = (t - start_s) / blend_s;
  if (u >= 1.0) return {1.0, 0.0};
  const real um = 1.0 - u;
  return {u * u * u * (10.0 - 15.0 * u + 6.0 * u * u), 30.0 * u * u * um * um / blend_s};
}

HandoverVelocityController::HandoverVelocityController(PrimaryVelocityController primary,
                                                       PolarVelocityController polar,
                                                       real rest_time_s,
                                                       const HandoverParams& p)
    : primary_(std::move(primary)), polar_(std::move(polar)),
      start_s_(rest_time_s + p.delay_s), blend_s_(p.blend_s) {
  p.validate();
  if (!std::isfinite(rest_time_s))
    NHTRACK_THROW(InvalidInput("velocity_controller.final_approach", "polar",
                       "the reference never comes to rest, so there is no final approach to "
                       "hand over to"));
}

void HandoverVelocityController::compute(real t, const Pose& q, const Velocity& x2,
                                         const ReferenceSample& r, VelocityCommand& out) const {
  compute(t, q, x2, r, shared_trig(t, q, r), out);
}

void HandoverVelocityController::compute(real t, const Pose& q, const Velocity& x2,
                                         const ReferenceSample& r, const SharedTrig& tr,
                                         VelocityCommand& out) const {
  const BlendWeight b = handover_weight(t, start_s_, blend_s_);
  auto primary = [&](VelocityCommand& o) {
    std::visit([&](const auto& k) { k.compute(t, q, x2, r, tr, o); }, primary_);
  };
  if (b.sigma == 0.0 && b.sigma_dot == 0.0) {
    primary(out);
    return;
  }
  if (b.sigma == 1.0 && b.sigma_dot == 0.0) {
    polar_.compute(t, q, x2, r, tr, out);
    return;
  }
  VelocityCommand p, z;
  primary(p);
  polar_.compute(t, q, x2, r, tr, z);
  const real a = 1.0 - b.sigma;
  out.v = a * p.v + b.sigma * z.v;
  out.w = a * p.w + b.sigma * z.w;
  out.v_dot = a * p.v_dot + b.sigma * z.v_dot + b.sigma_dot * (z.v - p.v);
  out.w_dot = a * p.w_dot + b.sigma * z.w_dot + b.sigma_dot * (z.w - p.w);
}

Velocity HandoverVelocityController::command(real t, const Pose& q,
                                             const ReferenceSample& r) const {
  return command(t, q, r, shared_trig(t, q, r));
}

Velocity HandoverVelocityController::command(real t, const Pose& q, const ReferenceSample& r,
                                             const SharedTrig& tr) const {
  const BlendWeight b = handover_weight(t, start_s_, blend_s_);
  auto primary = [&] {
    return std::visit([&](const auto& k) { return k.command(t, q, r, tr); }, primary_);
  };
  if (b.sigma == 0.0) return primary();
  if (b.sigma == 1.0) return polar_.command(t, q, r, tr);
  const Velocity p = primary();
  const Velocity z = polar_.command(t, q, r, tr);
  return {(1.0 - b.sigma) * p.v + b.sigma * z.v, (1.0 - b.sigma) * p.w + b.sigma * z.w};
}

}  // namespace nhtrack
