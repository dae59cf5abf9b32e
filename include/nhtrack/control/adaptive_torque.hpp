// Adaptive computed-torque controller, paper eqs. (18)-(20) (NOTES items 7-10).
//
// With e = x2 - x2* (x2 = (v, w) true, x2* from the velocity controller), the regressor
//   Y = [ dv*/dt   0       v   0 ]      Theta = (M [kg], I [kg m^2], b_v [N s/m], b_w [N m s])
//       [ 0        dw*/dt  0   w ]
// satisfies Mbar dx2*/dt + G(x2) = Y Theta for the plant (6) with viscous friction. When
// friction is not modelled, the last two columns are dropped (p = 2, Theta = (M, I)), as in
// the paper's example (C = G = 0, Y = diag(dv*/dt, dw*/dt)).
//
// Control law and estimator rates:
//   tau_bar            = Y Theta_hat - F tau_m_hat - K_p e                          (18)
//   dTheta_hat/dt      = -Gamma^{-1} Y^T e                                          (19)
//   dtau_m_hat/dt      = E tau_m_hat + P^{-1} F^T e                                 (20)
// tau_bar is (force [N], yaw torque [N m]); tau_m_hat is the internal-model state of the
// disturbance tau_bar_d = tau_l + F tau_m, d tau_m/dt = E tau_m (Assumption 2).
// K_p (2x2), Gamma (p x p) and P (3x3) must be symmetric positive definite; PE + E^T P must be
// negative semidefinite. Then, with Theta_tilde = Theta_hat - Theta and
// tau_tilde = tau_m_hat - tau_m,
//   V = 1/2 e^T Mbar e + 1/2 Theta_tilde^T Gamma Theta_tilde + 1/2 tau_tilde^T P tau_tilde
//   dV/dt = -e^T K_p e + e^T tau_l + 1/2 tau_tilde^T (P E + E^T P) tau_tilde      (exact).
//
// Non-adaptive baseline (adaptive = false): Theta_hat stays at its initial value, and the
// disturbance estimate is not used (tau_m_hat = 0, no rate): tau_bar = Y Theta_hat - K_p e.
//
// Estimates are ODE state owned by the caller (the simulator integrates them with the plant);
// this class holds only immutable parameters and their precomputed inverses.
#pragma once

#include "nhtrack/control/velocity_controller.hpp"
#include "nhtrack/core/types.hpp"

namespace nhtrack {

constexpr int kMaxParams = 4;  // (M, I, b_v, b_w)

struct AdaptiveTorqueParams {
  bool adaptive = true;
  bool model_friction = false;  // p = 4 if true, else p = 2
  Mat2 kp = (Mat2() << 10.0, 0.0, 0.0, 8.0).finished();  // diag(k2 [N s/m], k3 [N m s])
  Mat4 gamma = Mat4::Identity();  // only the leading p x p block is used
  Mat3 p = Mat3::Identity();
  Mat3 e = (Mat3() << 0.0, 3.0, 0.0, -3.0, 0.0, 0.0, 0.0, 0.0, 0.0).finished();
  Mat23 f = (Mat23() << 1.0, 0.0, 1.0, 0.0, 1.0, 1.0).finished();
  Vec4 theta_hat0 = Vec4::Zero();  // entries beyond p must be 0
  Vec3 tau_m_hat0 = Vec3::Zero();

  int num_params() const { return model_friction ? 4 : 2; }
  // Throws InvalidInput unless all entries are finite, K_p, Gamma (p x p block) and P are
  // symmetric positive definite, and P E + E^T P is negative semidefinite.
  void validate(const char* prefix = "torque_controller") const;
};

struct TorqueOutput {
  Vec2 tau_bar = Vec2::Zero();         // (18)
  Vec4 theta_hat_dot = Vec4::Zero();   // (19), zero beyond p and when not adaptive
  Vec3 tau_m_hat_dot = Vec3::Zero();   // (20), zero when not adaptive
};

class AdaptiveTorqueController {
 public:
  explicit AdaptiveTorqueController(const AdaptiveTorqueParams& p);
  const AdaptiveTorqueParams& params() const { return p_; }
  int num_params() const { return p_.num_params(); }

  // Regressor Y(x2, dx2*/dt) (2 x 4; zero columns beyond p).
  Mat24 regressor(const Velocity& x2, const VelocityCommand& cmd) const;

  void compute(const Velocity& x2, const VelocityCommand& cmd, const Vec4& theta_hat,
               const Vec3& tau_m_hat, TorqueOutput& out) const;

  // Estimator rates for a given error and regressor (used by the sampled-data loop).
  void rates(const Mat24& y, const Vec2& e, const Vec3& tau_m_hat, Vec4& theta_hat_dot,
             Vec3& tau_m_hat_dot) const;

 private:
  AdaptiveTorqueParams p_;
  Mat4 gamma_inv_;  // inverse of the p x p block, zero elsewhere
  Eigen::Matrix<double, 3, 2> p_inv_ft_;  // P^{-1} F^T
};

}  // namespace nhtrack
