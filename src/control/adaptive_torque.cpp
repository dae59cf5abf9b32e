#include "nhtrack/control/adaptive_torque.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <sstream>
#include <string>

#include "nhtrack/core/error.hpp"

namespace nhtrack {
namespace {

template <class M>
std::string matrix_text(const M& m) {
  std::ostringstream os;
  os << "[";
  for (int i = 0; i < m.rows(); ++i) {
    os << (i ? ", [" : "[");
    for (int j = 0; j < m.cols(); ++j) os << (j ? ", " : "") << format_number(m(i, j));
    os << "]";
  }
  os << "]";
  return os.str();
}

template <class M>
void require_finite(const M& m, const std::string& field) {
  if (!m.allFinite()) throw InvalidInput(field, matrix_text(m), "all entries must be finite");
}

void require_spd(const Eigen::MatrixXd& m, const std::string& field) {
  require_finite(m, field);
  const double scale = m.cwiseAbs().maxCoeff();
  if (!((m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * scale))
    throw InvalidInput(field, matrix_text(m), "must be symmetric");
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  if (!(es.eigenvalues().minCoeff() > 0.0))
    throw InvalidInput(field, matrix_text(m),
                       "must be positive definite (smallest eigenvalue " +
                           format_number(es.eigenvalues().minCoeff()) + ")");
}

}  // namespace

void AdaptiveTorqueParams::validate(const char* prefix) const {
  const std::string pf(prefix);
  const int np = num_params();
  require_spd(kp, pf + ".kp");
  require_spd(gamma.topLeftCorner(np, np), pf + ".gamma");
  require_spd(p, pf + ".p");
  require_finite(e, pf + ".e");
  require_finite(f, pf + ".f");
  require_finite(theta_hat0, pf + ".theta_hat0");
  require_finite(tau_m_hat0, pf + ".tau_m_hat0");
  const Mat3 sym = p * e + e.transpose() * p;
  Eigen::SelfAdjointEigenSolver<Mat3> es(sym);
  const double top = es.eigenvalues().maxCoeff();
  if (top > 1e-12 * (1.0 + sym.cwiseAbs().maxCoeff()))
    throw InvalidInput(pf + ".e", matrix_text(e),
                       "P E + E^T P must be negative semidefinite (largest eigenvalue " +
                           format_number(top) + ")");
  for (int i = np; i < kMaxParams; ++i) {
    if (theta_hat0(i) != 0.0)
      throw InvalidInput(pf + ".theta_hat0", matrix_text(theta_hat0.transpose()),
                         "has " + std::to_string(kMaxParams) +
                             " entries but friction is not modelled (p = 2); give 2 entries");
  }
}

AdaptiveTorqueController::AdaptiveTorqueController(const AdaptiveTorqueParams& p) : p_(p) {
  p_.validate();
  const int np = p_.num_params();
  gamma_inv_.setZero();
  gamma_inv_.topLeftCorner(np, np) = p_.gamma.topLeftCorner(np, np).inverse();
  p_inv_ft_ = p_.p.ldlt().solve(p_.f.transpose());
}

Mat24 AdaptiveTorqueController::regressor(const Velocity& x2, const VelocityCommand& cmd) const {
  Mat24 y = Mat24::Zero();
  y(0, 0) = cmd.v_dot;
  y(1, 1) = cmd.w_dot;
  if (p_.model_friction) {
    y(0, 2) = x2.v;
    y(1, 3) = x2.w;
  }
  return y;
}

void AdaptiveTorqueController::rates(const Mat24& y, const Vec2& e, const Vec3& tau_m_hat,
                                     Vec4& theta_hat_dot, Vec3& tau_m_hat_dot) const {
  if (!p_.adaptive) {
    theta_hat_dot.setZero();
    tau_m_hat_dot.setZero();
    return;
  }
  // (19), (20)
  theta_hat_dot.noalias() = -gamma_inv_ * (y.transpose() * e);
  tau_m_hat_dot.noalias() = p_.e * tau_m_hat + p_inv_ft_ * e;
}

void AdaptiveTorqueController::compute(const Velocity& x2, const VelocityCommand& cmd,
                                       const Vec4& theta_hat, const Vec3& tau_m_hat,
                                       TorqueOutput& out) const {
  const Mat24 y = regressor(x2, cmd);
  const Vec2 e(x2.v - cmd.v, x2.w - cmd.w);
  // (18)
  out.tau_bar.noalias() = y * theta_hat - p_.kp * e;
  if (p_.adaptive) out.tau_bar.noalias() -= p_.f * tau_m_hat;
  rates(y, e, tau_m_hat, out.theta_hat_dot, out.tau_m_hat_dot);
}

}  // namespace nhtrack
