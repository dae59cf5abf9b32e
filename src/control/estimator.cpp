// The estimators of Theta (include/nhtrack/control/estimator.hpp; docs/derivation.md section 19).
#include "nhtrack/control/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/LU>

#include "nhtrack/core/error.hpp"

namespace nhtrack {

const char* to_string(EstimatorType t) {
  return t == EstimatorType::kGradient ? "gradient" : t == EstimatorType::kComposite ? "composite" : "least_squares";
}

namespace {

// a value given (finite and > 0, or >= 0 / >= 1 for some), or the default
void given_or(real v, real dflt, const std::string& field, real min, bool strict, real& out) {
  out = dflt;
  if (std::isnan(v)) return;
  if (!std::isfinite(v) || (strict ? !(v > min) : !(v >= min)))
    NHTRACK_THROW(InvalidInput(field, format_number(v),
                               std::string("must be finite and ") + (strict ? "> " : ">= ") + format_number(min)));
  out = v;
}

}  // namespace

void resolve_estimator(const AdaptiveTorqueParams& p, real rate_hz, real limit_n_m, ResolvedEstimator& r,
                       const char* prefix) {
  r = ResolvedEstimator{};
  const EstimatorParams& e = p.estimator;
  r.type = e.type;
  if (e.type == EstimatorType::kGradient) return;
  const std::string pf = std::string(prefix) + ".estimator.";
  ErrorCapture check{ErrorCapture::Internal{}};
  // the scale: the nominals, else the initial estimates
  const real m_nom = std::isnan(p.nominal_mass_kg) ? p.theta_hat0(0) : p.nominal_mass_kg;
  const real i_nom = std::isnan(p.nominal_yaw_inertia_kg_m2) ? p.theta_hat0(1) : p.nominal_yaw_inertia_kg_m2;
  if (!(m_nom > 0.0) || !(i_nom > 0.0) || !std::isfinite(m_nom) || !std::isfinite(i_nom))
    NHTRACK_THROW(InvalidInput(pf + "type", to_string(e.type),
                               "needs a scale for M and I: set " + std::string(prefix) +
                                   ".nominal_mass_kg and nominal_yaw_inertia_kg_m2, or theta_hat0's M and I > 0"));
  const real r_w = p.wheel_radius_m, rr = p.half_track_m;
  if (!(r_w > 0.0) || !(rr > 0.0) || !std::isfinite(r_w) || !std::isfinite(rr))
    NHTRACK_THROW(InvalidInput(pf + "type", to_string(e.type), "needs the geometry (robot.wheel_radius_m, half_track_m)"));
  if (!(rate_hz > 0.0))
    NHTRACK_THROW(InvalidInput(pf + "type", to_string(e.type),
                               "needs the sampled-data loop: set control.rate_hz (10 to 10000 Hz)"));
  if (check.failed()) return;
  r.weight = Vec2(1.0, 1.0 / (rr * rr));
  given_or(e.filter_time_constant_s, std::max<real>(20.0 / rate_hz, 0.2), pf + "filter_time_constant_s", 0.0, true, r.filter_time_constant_s);
  // |W0_i|_N^2 of each column at full torque (or at 10 m/s^2, 10 rad/s^2 without a limit)
  const bool limited = std::isfinite(limit_n_m) && limit_n_m > 0.0;
  const real a0 = limited ? 2.0 * limit_n_m / (r_w * m_nom) : 10.0;
  const real alpha0 = limited ? 2.0 * limit_n_m * rr / (r_w * i_nom) : 10.0;
  const int np = p.num_params();
  Vec4 w0sq = Vec4::Zero();
  w0sq(0) = a0 * a0;
  w0sq(1) = alpha0 * alpha0 * r.weight(1);  // the yaw torque row, weighted by 1/R^2
  if (p.model_friction) {
    w0sq(2) = 1.0;                 // v = 1 m/s
    w0sq(3) = r.weight(1);         // w = 1 rad/s in the torque row
  } else if (p.wheel_friction.enabled) {
    w0sq(2) = 4.0 / (r_w * r_w);                     // both smooth signs 1
    w0sq(3) = 4.0 / (r_w * r_w * r_w * r_w);         // v = 1 m/s: 2 v / r^2
  }
  const real t_s = r.filter_time_constant_s;
  // kappa: the time constant T_s at full-torque excitation, for M and for I
  const Mat4 gamma_inv = p.gamma.inverse();  // the padding beyond p is the identity
  given_or(e.prediction_gain_s_per_kg, 1.0 / (t_s * gamma_inv(0, 0) * a0 * a0),
                                  pf + "prediction_gain_s_per_kg", 0.0, false, r.prediction_gain(0));
  given_or(e.prediction_gain_yaw_s_per_kg_m2, 1.0 / (t_s * gamma_inv(1, 1) * alpha0 * alpha0),
                                  pf + "prediction_gain_yaw_s_per_kg_m2", 0.0, false, r.prediction_gain(1));
  given_or(e.initial_information_s, t_s, pf + "initial_information_s", 0.0, true, r.initial_information_s);
  given_or(e.forgetting_rate_per_s, 0.01, pf + "forgetting_rate_per_s", 0.0, false, r.forgetting_rate_per_s);
  given_or(e.max_gain_ratio, 1.0, pf + "max_gain_ratio", 1.0, false, r.max_gain_ratio);
  for (int i = 0; i < np; ++i) r.p0_diagonal(i) = 1.0 / (r.initial_information_s * w0sq(i));
}

Mat24 friction_regressor(const AdaptiveTorqueParams& p, const Velocity& x2) {
  Mat24 y = Mat24::Zero();
  if (p.model_friction) {
    y(0, 2) = x2.v;
    y(1, 3) = x2.w;
  } else if (p.wheel_friction.enabled) {
    const real r = p.wheel_radius_m, rr = p.half_track_m;
    const real inv_ws = 1.0 / p.wheel_friction.sign_smoothing_rad_per_s;
    const real s_r = std::tanh((x2.v + rr * x2.w) / r * inv_ws);
    const real s_l = std::tanh((x2.v - rr * x2.w) / r * inv_ws);
    y(0, 2) = (s_r + s_l) / r;
    y(1, 2) = rr * (s_r - s_l) / r;
    y(0, 3) = 2.0 * x2.v / (r * r);
    y(1, 3) = 2.0 * rr * rr * x2.w / (r * r);
  }
  return y;
}

Mat24 filtered_regressor(const EstimatorState& s, const Velocity& x2, real t) {
  Mat24 w = s.friction_filtered;
  w(0, 0) = (x2.v - s.velocity_filtered(0)) / t;
  w(1, 1) = (x2.w - s.velocity_filtered(1)) / t;
  return w;
}

void advance_filters(EstimatorState& s, const Velocity& x2_last, const Mat24& y0_last, const Velocity& x2,
                     const Mat24& y0, real h, real t, real decay) {
  // input held (torque): x += (1 - d) (u - x); input linear from u0 to u1 (velocity, Y_0):
  // x(h) = d x + (1 - d) u0 + (u1 - u0) (1 - T (1 - d) / h)
  const real g = 1.0 - decay;
  const real ramp = 1.0 - t * g / h;
  s.torque_filtered += g * (s.torque_last - s.torque_filtered);
  const Vec2 u0(x2_last.v, x2_last.w), u1(x2.v, x2.w);
  s.velocity_filtered = decay * s.velocity_filtered + g * u0 + ramp * (u1 - u0);
  s.friction_filtered = decay * s.friction_filtered + g * y0_last + ramp * (y0 - y0_last);
}

Vec4 composite_rate(const ResolvedEstimator& r, const Mat4& gamma_inv, const Mat24& w, const Vec2& eps) {
  const Vec2 k_eps = r.prediction_gain.cwiseProduct(eps);
  return -(gamma_inv * (w.transpose() * k_eps));
}

void least_squares_step(const ResolvedEstimator& r, int np, const Mat24& w, const Vec2& tau_f, real h,
                        Mat4& p, Vec4& theta_hat) {
  // bounded forgetting: P grows by exp(beta h) only up to tr(P P0^{-1}) = p rho
  if (r.forgetting_rate_per_s > 0.0) {
    real ratio = 0.0;
    for (int i = 0; i < np; ++i) ratio += p(i, i) / r.p0_diagonal(i);
    const real cap = static_cast<real>(np) * r.max_gain_ratio;
    real grow = std::exp(r.forgetting_rate_per_s * h);
    if (ratio * grow > cap) grow = ratio < cap ? cap / ratio : 1.0;
    p *= grow;
  }
  // P^{-1} += h W^T N W, Theta_hat the least-squares solution: with S = N^{-1} / h + W P W^T,
  // K = P W^T S^{-1}, Theta_hat -= K eps, P -= K W P (the matrix inversion lemma)
  const Vec2 eps = w * theta_hat - tau_f;
  Mat2 s = w * p * w.transpose();
  s(0, 0) += 1.0 / (h * r.weight(0));
  s(1, 1) += 1.0 / (h * r.weight(1));
  const Eigen::Matrix<real, 4, 2> k = p * w.transpose() * s.inverse();
  theta_hat.noalias() -= k * eps;
  const Mat4 kwp = k * (w * p);
  p -= kwp;
  p = (0.5 * (p + p.transpose())).eval();
  for (int i = np; i < kMaxParams; ++i) theta_hat(i) = 0.0;
}

}  // namespace nhtrack
