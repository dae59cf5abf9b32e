// The estimators of Theta (include/nhtrack/control/estimator.hpp; docs/derivation.md section 19).
#include "nhtrack/control/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>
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

FullTorqueScales full_torque_scales(const AdaptiveTorqueParams& p, real limit_n_m, real m_n, real i_n) {
  const real r_w = p.wheel_radius_m, rr = p.half_track_m;
  const bool limited = std::isfinite(limit_n_m) && limit_n_m > 0.0;
  FullTorqueScales f;
  f.a0 = limited ? 2.0 * limit_n_m / (r_w * m_n) : 10.0;
  f.alpha0 = limited ? 2.0 * limit_n_m * rr / (r_w * i_n) : 10.0;
  f.sq = Vec4::Zero();
  f.sq(0) = f.a0 * f.a0;
  f.sq(1) = f.alpha0 * f.alpha0;
  if (p.model_friction) {
    f.sq(2) = 1.0;  // v = 1 m/s
    f.sq(3) = 1.0;  // w = 1 rad/s
  } else if (p.wheel_friction.enabled) {
    f.sq(2) = 4.0 / (r_w * r_w);              // both smooth signs 1
    f.sq(3) = 4.0 / (r_w * r_w * r_w * r_w);  // v = 1 m/s: 2 v / r^2
  }
  return f;
}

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
  // |W0_i|_N^2 of each column at full torque (derived_settings.hpp), the torque row by 1/R^2
  const int np = p.num_params();
  const FullTorqueScales fs = full_torque_scales(p, limit_n_m, m_nom, i_nom);
  const real a0 = fs.a0, alpha0 = fs.alpha0;
  Vec4 w0sq = fs.sq;
  w0sq(1) *= r.weight(1);
  if (p.model_friction) w0sq(3) *= r.weight(1);  // w = 1 rad/s in the torque row
  given_or(e.torque_lag_s, 0.0, pf + "torque_lag_s", 0.0, false, r.torque_lag_s);
  if (r.torque_lag_s > 1.0)
    NHTRACK_THROW(InvalidInput(pf + "torque_lag_s", format_number(r.torque_lag_s), "must be within [0, 1] s"));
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
  for (int i = 0; i < np; ++i) r.column_scale(i) = std::sqrt(w0sq(i));
  given_or(e.identification_window_s, 10.0, pf + "identification_window_s", 0.0, true, r.identification_window_s);
  given_or(e.min_excitation, 0.02, pf + "min_excitation", 0.0, true, r.min_excitation);
  if (e.hold_unexcited != -1 && e.hold_unexcited != 0 && e.hold_unexcited != 1)
    NHTRACK_THROW(InvalidInput(pf + "hold_unexcited", std::to_string(e.hold_unexcited), "must be true or false"));
  r.hold_unexcited = e.hold_unexcited != 0;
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

Mat24 measured_regressor(const AdaptiveTorqueParams& p, const Velocity& x2) {
  Mat24 y = friction_regressor(p, x2);
  const real d = p.com_offset_m;
  if (d != 0.0) {
    y(0, 0) = -d * x2.w * x2.w;
    y(1, 0) = d * x2.v * x2.w;
  }
  return y;
}

Mat24 filtered_regressor(const EstimatorState& s, const Velocity& x2, real t) {
  Mat24 w = s.friction_filtered;
  // the acceleration columns; the mass column's (0, 0) also holds the filtered centre-of-mass
  // term when there is one (measured_regressor), else 0
  const real v_acc = (x2.v - s.velocity_filtered(0)) / t;
  w(0, 0) = w(0, 0) != 0.0 ? w(0, 0) + v_acc : v_acc;
  w(1, 1) = (x2.w - s.velocity_filtered(1)) / t;
  return w;
}

void advance_filters(EstimatorState& s, const Velocity& x2_last, const Mat24& y0_last, const Velocity& x2,
                     const Mat24& y0, real h, real t, real decay, real lag, real lag_decay) {
  // input held (torque): x += (1 - d) (u - x); input linear from u0 to u1 (velocity, Y_0):
  // x(h) = d x + (1 - d) u0 + (u1 - u0) (1 - T (1 - d) / h)
  const real g = 1.0 - decay;
  const real ramp = 1.0 - t * g / h;
  if (lag > 0.0) {
    // the command through the lag, then the filter (estimator.hpp): the cascade's term
    // T_a (e^{-h/T_a} - e^{-h/T}) / (T_a - T) = (T_a / (T_a - T)) e^{-h/T} expm1(h (T_a - T) / (T T_a)),
    // without cancellation however near T_a is to T, and (h / T) e^{-h/T} at T_a = T
    const real dl = lag - t;
    const real k = dl != 0.0 ? lag / dl * decay * std::expm1(h * dl / (t * lag)) : (h / t) * decay;
    const Vec2 z0 = s.torque_applied - s.command_last;
    s.torque_filtered += g * (s.torque_last - s.torque_filtered) + k * z0;
    s.torque_applied = s.command_last + lag_decay * z0;
  } else {
    s.torque_filtered += g * (s.torque_last - s.torque_filtered);
  }
  const Vec2 u0(x2_last.v, x2_last.w), u1(x2.v, x2.w);
  s.velocity_filtered = decay * s.velocity_filtered + g * u0 + ramp * (u1 - u0);
  s.friction_filtered = decay * s.friction_filtered + g * y0_last + ramp * (y0 - y0_last);
}

Vec4 composite_rate(const ResolvedEstimator& r, const Mat4& gamma_inv, const Mat24& w, const Vec2& eps) {
  const Vec2 k_eps = r.prediction_gain.cwiseProduct(eps);
  return -(gamma_inv * (w.transpose() * k_eps));
}

void advance_information(const ResolvedEstimator& r, int np, const Mat24& w, const Vec2& eps, real decay,
                         EstimatorState& s) {
  const real h_eff = r.identification_window_s * (1.0 - decay);  // the held W's weight in J
  const Eigen::Matrix<real, 4, 2> wtn = w.transpose() * r.weight.asDiagonal();
  s.information = decay * s.information + h_eff * (wtn * w);
  for (int i = np; i < kMaxParams; ++i) {
    s.information.row(i).setZero();
    s.information.col(i).setZero();
  }
  // G: W^T N diag(eps^2) N W with the window's weight squared (the variance of a weighted sum)
  const Vec2 e2(eps(0) * eps(0), eps(1) * eps(1));
  const real decay2 = decay * decay;
  s.residual_information = decay2 * s.residual_information +
                           0.5 * r.identification_window_s * (1.0 - decay2) * (wtn * e2.asDiagonal() * wtn.transpose());
  for (int i = np; i < kMaxParams; ++i) {
    s.residual_information.row(i).setZero();
    s.residual_information.col(i).setZero();
  }
}

void identify(const ResolvedEstimator& r, int np, const EstimatorState& s, Identification& out) {
  out.available = true;
  // Jc = S^-1 J S^-1 / T_w, the padding beyond p excited (it never moves)
  Mat4 jc = Mat4::Zero();
  for (int i = 0; i < kMaxParams; ++i)
    for (int j = 0; j < kMaxParams; ++j)
      jc(i, j) = i < np && j < np ? s.information(i, j) / (r.column_scale(i) * r.column_scale(j) *
                                                            r.identification_window_s)
                                  : (i == j ? 1e30 : 0.0);
  const Eigen::SelfAdjointEigenSolver<Mat4> eig(jc);
  const Vec4& lambda = eig.eigenvalues();  // ascending
  const Mat4& v = eig.eigenvectors();
  const real floor = r.min_excitation * r.min_excitation;
  out.min_eigenvalue = std::max<real>(lambda(0), 0.0);
  Mat4 ve_vet = Mat4::Zero();   // V_e V_e^T
  Mat4 cov = Mat4::Zero();      // V_e diag(1/lambda_e) V_e^T
  for (int k = 0; k < kMaxParams; ++k) {
    if (!(lambda(k) >= floor)) continue;
    const Vec4 vk = v.col(k);
    ve_vet += vk * vk.transpose();
    if (lambda(k) < 1e29) cov += vk * vk.transpose() / lambda(k);
  }
  out.excited = 0;
  out.sd = Vec4::Constant(std::numeric_limits<real>::quiet_NaN());
  // Gc = S^-1 G S^-1 / T_w; the sandwich C Gc C
  Mat4 gc = Mat4::Zero();
  for (int i = 0; i < np; ++i)
    for (int j = 0; j < np; ++j)
      gc(i, j) = s.residual_information(i, j) /
                 (r.column_scale(i) * r.column_scale(j) * r.identification_window_s);
  const Mat4 sandwich = cov * gc * cov;
  const real scale = 2.0 * r.filter_time_constant_s / r.identification_window_s;
  for (int i = 0; i < np; ++i) {
    // the part of e_i in the excited directions: (V_e V_e^T)_ii of ||e_i||^2 = 1
    if (ve_vet(i, i) >= 0.5) {
      out.excited |= 1u << i;
      out.sd(i) = std::sqrt(std::max<real>(scale * sandwich(i, i), 0.0)) / r.column_scale(i);
    } else {
      out.sd(i) = std::numeric_limits<real>::infinity();
    }
  }
  if (r.hold_unexcited) {
    // S^-1 (V_e V_e^T) S
    for (int i = 0; i < kMaxParams; ++i)
      for (int j = 0; j < kMaxParams; ++j) out.hold(i, j) = ve_vet(i, j) * r.column_scale(j) / r.column_scale(i);
  } else {
    out.hold.setIdentity();
  }
}

void least_squares_step(const ResolvedEstimator& r, int np, const Mat24& w, const Vec2& tau_f, real h,
                        Mat4& p, Vec4& theta_hat, const Mat4& hold) {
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
  theta_hat.noalias() -= hold * (k * eps);
  const Mat4 kwp = k * (w * p);
  p -= kwp;
  p = (0.5 * (p + p.transpose())).eval();
  for (int i = np; i < kMaxParams; ++i) theta_hat(i) = 0.0;
}

}  // namespace nhtrack
