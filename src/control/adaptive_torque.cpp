// The adaptive computed-torque controller (18)-(20) (adaptive_torque.hpp); its parameters' checks
// are in adaptive_torque_params.cpp.
#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/control/estimator.hpp"
#include "nhtrack/core/error.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace nhtrack {

namespace {

// P^{-1} F^T of the q x q block (zero rows beyond q), as one 4 x 4 LDLT of P: validate()
// requires P's padding beyond q to be the identity and F's to be 0, which leave the q rows
// unchanged (LDLT's diagonal pivoting eliminates the padding without touching the q x q
// block). test_internal_model checks it bit for bit against the q x q solve, for each q. One
// instantiation of Eigen's LDLT, not one per q, saves compile time (docs/build.md).
Eigen::Matrix<real, 4, 2> internal_model_gain(const AdaptiveTorqueParams& p) {
  return p.p.ldlt().solve(p.f.transpose());
}

}  // namespace

AdaptiveTorqueController::AdaptiveTorqueController(const AdaptiveTorqueParams& p) : p_(p) {
  {
    ErrorCapture check{ErrorCapture::Internal{}};  // without exceptions: stop at a failed check (valid() is false)
    p_.validate();
    if (check.failed()) {
      valid_ = false;
      return;
    }
  }
  const int np = p_.num_params();
  gamma_inv_.setZero();
  gamma_inv_.topLeftCorner(np, np) = p_.gamma.topLeftCorner(np, np).inverse();
  p_inv_ft_ = internal_model_gain(p_);
  kp_ = p_.effective_kp();
  np_ = np;
  robust_ = p_.robust.leakage != Leakage::kNone || p_.robust.dead_zone_m_per_s > 0.0 ||
            (p_.robust.excitation_threshold.array() > 0.0).any();
  if (p_.projection) {
    const Vec2 m = p_.effective_projection_mass_kg(), i = p_.effective_projection_yaw_inertia_kg_m2();
    lo_(0) = m(0);
    hi_(0) = m(1);
    lo_(1) = i(0);
    hi_(1) = i(1);
  }
  theta0_ = p_.effective_theta0();
}

Mat24 AdaptiveTorqueController::regressor(const Velocity& x2, const VelocityCommand& cmd) const {
  // the friction columns as the estimators' (estimator.hpp): viscous at the measured velocity;
  // the per-wheel Coulomb (smooth sign) and viscous columns at the commanded one
  Mat24 y = friction_regressor(p_, p_.model_friction ? x2 : Velocity{cmd.v, cmd.w});
  y(0, 0) = cmd.v_dot;
  y(1, 1) = cmd.w_dot;
  const real d = p_.com_offset_m;
  if (d != 0.0) {  // C(x2) x2* = M d (-w w*, w v*)
    y(0, 0) -= d * x2.w * cmd.w;
    y(1, 0) += d * x2.w * cmd.v;
  }
  return y;
}

void AdaptiveTorqueController::rates(const Mat24& y, const Vec2& e, const Vec4& theta_hat,
                                     const Vec4& tau_m_hat, Vec4& theta_hat_dot,
                                     Vec4& tau_m_hat_dot) const {
  if (!p_.adaptive) {
    theta_hat_dot.setZero();
    tau_m_hat_dot.setZero();
    return;
  }
  // (19), (20)
  theta_hat_dot.noalias() = -gamma_inv_ * (y.transpose() * e);
  if (robust_) {
    const RobustAdaptation& r = p_.robust;
    // |e|_w [m/s] (R = 0 when no geometry is given: then neither the dead zone nor
    // e_modification is on, validate())
    const real rr = std::isfinite(p_.half_track_m) ? p_.half_track_m : 0.0;
    const real en = std::hypot(e(0), rr * e(1));
    // continuous dead zone
    if (r.dead_zone_m_per_s > 0.0)
      theta_hat_dot *= en > r.dead_zone_m_per_s ? 1.0 - r.dead_zone_m_per_s / en : 0.0;
    // excitation gate of the M and I directions
    for (int i = 0; i < 2; ++i) {
      const real a = r.excitation_threshold(i);
      if (a > 0.0) theta_hat_dot(i) *= std::clamp(std::abs(y(i, i)) / a - 1.0, 0.0, 1.0);
    }
    // leakage toward theta0
    if (r.leakage != Leakage::kNone) {
      const real sigma = r.leakage == Leakage::kSigma ? r.sigma_per_s : r.e_modification_per_m * en;
      theta_hat_dot.head(np_) -= sigma * (theta_hat.head(np_) - theta0_.head(np_));
    }
  }
  project_rate(theta_hat, theta_hat_dot);
  tau_m_hat_dot.noalias() = p_.e * tau_m_hat + p_inv_ft_ * e;
}

void AdaptiveTorqueController::project_rate(const Vec4& theta_hat, Vec4& theta_hat_dot) const {
  if (!p_.projection) return;
  // no outward rate on (or beyond) a face of the box
  for (int i = 0; i < 2; ++i) {
    const real r = theta_hat_dot(i);
    if ((theta_hat(i) >= hi_(i) && r > 0.0) || (theta_hat(i) <= lo_(i) && r < 0.0)) theta_hat_dot(i) = 0.0;
  }
}

void AdaptiveTorqueController::clamp_to_box(Vec4& theta_hat) const {
  if (!p_.projection) return;
  theta_hat = theta_hat.cwiseMax(lo_).cwiseMin(hi_);
}

void AdaptiveTorqueController::compute(const Velocity& x2, const VelocityCommand& cmd,
                                       const Vec4& theta_hat, const Vec4& tau_m_hat,
                                       TorqueOutput& out, bool with_rates) const {
  const Mat24 y = regressor(x2, cmd);
  const Vec2 e(x2.v - cmd.v, x2.w - cmd.w);
  // (18)
  out.tau_bar.noalias() = y * theta_hat - kp_ * e;
  if (p_.adaptive) out.tau_bar.noalias() -= p_.f * tau_m_hat;
  if (with_rates) rates(y, e, theta_hat, tau_m_hat, out.theta_hat_dot, out.tau_m_hat_dot);
}

}  // namespace nhtrack
