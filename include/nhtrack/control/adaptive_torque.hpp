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
// K_p (2x2), Gamma (p x p) and P (q x q) must be symmetric positive definite; PE + E^T P must be
// negative semidefinite.
//
// Internal-model size q (1 to 4; the paper's q = 3, the size of E): E is q x q, F 2 x q, P q x q,
// tau_m_hat q entries; they are stored padded to 4 with zeros (P with the identity), and the
// padded entries have zero rate. q = 4 allows a constant load per channel next to the paper's
// oscillator (beyond the paper; docs/derivation.md section 18):
//   E = [[0, w, 0, 0], [-w, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]],  F = [[1, 0, 1, 0], [0, 1, 0, 1]]
// so that any constant (force, torque) = (c_v, c_w) [N, N m] is F (0, 0, c_v, c_w): the paper's
// F has the one constant column [1, 1], which rejects only loads equal in both channels, and a
// constant load that differs between them (per-wheel friction on a turn) leaves a steady error.
// The Lyapunov identity below holds for any q whose model contains the disturbance's. Then, with Theta_tilde = Theta_hat - Theta and
// tau_tilde = tau_m_hat - tau_m,
//   V = 1/2 e^T Mbar e + 1/2 Theta_tilde^T Gamma Theta_tilde + 1/2 tau_tilde^T P tau_tilde
//   dV/dt = -e^T K_p e + e^T tau_l + 1/2 tau_tilde^T (P E + E^T P) tau_tilde      (exact).
//
// Centre-of-mass offset (optional, com_offset_m = d [m] != 0; docs/derivation.md section 13).
// The plant M dv/dt - M d w^2 = tau_1, I dw/dt + M d v w = tau_2 is Mbar dx2/dt + C(x2) x2 =
// tau_bar with C(x2) = M d [[0, -w], [w, 0]], linear in M. The Slotine-Li computed torque
// takes C at the measured x2 and the command x2*:
//   Y Theta = Mbar dx2*/dt + C(x2) x2* + G,   C(x2) x2* = M d (-w w*, w v*),
// so the M column of Y gains the terms (-d w w*, d w v*):
//   Y = [ dv*/dt - d w w*   0        ... ]
//       [ d w v*            dw*/dt   ... ]
// and the estimate of the first moment M d is M_hat d (d is known, from the robot's drawing;
// it is not estimated). Then Mbar de/dt + C(x2) e = Y Theta_tilde - K_p e + ..., and C is skew
// (e^T C e = 0), so the identity below holds unchanged. d = 0 (the default) is the paper's
// C = 0, and the arithmetic is then exactly that without the term (no added zeros).
// With estimator composite or least_squares d must be 0 (their prediction regressor,
// estimator.hpp, has no C(x2) column).
//
// Non-adaptive baseline (adaptive = false): Theta_hat stays at its initial value, and the
// disturbance estimate is not used (tau_m_hat = 0, no rate): tau_bar = Y Theta_hat - K_p e.
//
// Gains as a loop bandwidth (optional): with bandwidth_rad_per_s = omega > 0,
//   K_p = omega diag(M_nominal [kg], I_nominal [kg m^2])            [N s/m, N m s]
// so that, with exact estimates, each velocity error decays like exp(-omega t) whatever the
// robot's size. The nominals are then required (never taken from robot.*, which is the ideal
// plant's truth); they only set the gain, the adaptive law (19) still learns M and I. kp is not
// used then. docs/derivation.md section 11.
//
// Parameter projection (optional; Ioannou and Sun): with projection, (19) is replaced by
//   dTheta_hat_i/dt = 0   if i in {M, I} and (Theta_hat_i >= max_i and raw_i > 0
//                                             or Theta_hat_i <= min_i and raw_i < 0),
//   dTheta_hat_i/dt = raw_i otherwise,        raw = -Gamma^{-1} Y^T e,
// the Gamma-metric projection of raw onto the tangent cone of the box
// [M_min, M_max] x [I_min, I_max]. It needs Gamma not to couple M or I with another parameter
// (rows/columns 0 and 1 of Gamma diagonal), so that the projection is per coordinate. For a
// true Theta inside the box, Theta_tilde^T Gamma (proj - raw) <= 0, hence
//   dV/dt <= -e^T K_p e + e^T tau_l + 1/2 tau_tilde^T (P E + E^T P) tau_tilde,
// and a continuous-time estimate that starts in the box stays in it (docs/derivation.md
// section 12). clamp_to_box() is the same projection for a discrete update (a sampled-data
// Euler step): clamping to a box is the Gamma-metric projection for such a Gamma, and it never
// increases |Theta_hat - Theta|_Gamma.
//
// Wheel friction in the regressor (optional, wheel_friction.enabled; beyond the paper). With the
// same Coulomb level c [N m] and viscous coefficient d [N m s] at each wheel, a wheel at speed
// omega_j [rad/s] loses c sgn(omega_j) + d omega_j. Through tau_bar = ((tau_R + tau_L)/r,
// R (tau_R - tau_L)/r) (r wheel radius, R half track) that is Y_f (c, d) with the columns
//   Y_c = [ (s_R + s_L) / r,  R (s_R - s_L) / r ],  s_j = tanh(omega*_j / omega_s)
//   Y_d = [ 2 v* / r^2,       2 R^2 w* / r^2    ]
// where omega*_j = (v* +- R w*) / r are the commanded wheel speeds and omega_s [rad/s] the
// smoothing speed. Both columns are taken of the commanded motion: the Coulomb term is then
// there at breakaway, is smooth so that it cannot chatter through zero speed, and neither
// column carries the velocity noise that is in e (which would bias c_hat and d_hat, as the
// paper's Y biases M_hat, docs/robustness.md). Theta = (M, I, c, d) (p = 4, in place of the
// paper's (b_v, b_w); the two cannot be combined). Against the true friction the difference is
// d (x2* - x2) = -d e, extra damping, plus c times a bounded sign error, a bounded disturbance
// in the V of (19) (docs/derivation.md section 15).
//
// Robust adaptation (optional, robust.*; Ioannou and Sun, Robust Adaptive Control, 1996,
// sections 8.4-8.5; docs/derivation.md section 15). With the raw rate r = -Gamma^{-1} Y^T e and
// the wheel-speed norm |e|_w = sqrt(e_v^2 + (R e_w)^2) [m/s]:
//   leakage sigma:           dTheta_hat/dt = g r - sigma (Theta_hat - theta0)          [sigma 1/s]
//   leakage e_modification:  dTheta_hat/dt = g r - sigma_e |e|_w (Theta_hat - theta0)  [sigma_e 1/m]
//   continuous dead zone:    g = max(0, 1 - d0 / |e|_w)    (g = 1 without a dead zone) [d0 m/s]
//   excitation gate:         the M rate is multiplied by clamp(|dv*/dt| / a_v - 1, 0, 1), the I
//                            rate by clamp(|dw*/dt| / a_w - 1, 0, 1): a direction that the
//                            regressor does not excite (a circle at constant speed) is frozen
//                            instead of being driven by noise [a_v m/s^2, a_w rad/s^2].
// theta0 is the nominal estimate the leakage pulls toward (not 0). Leakage makes
//   dV/dt <= -e^T K_p e + e^T tau_l - sigma/2 |Theta_tilde|_Gamma^2 + sigma/2 |Theta - theta0|_Gamma^2
// (plus the internal-model term), so Theta_hat is bounded for any bounded e and noise, at the
// price of a bias toward theta0. The gate and the dead zone scale r by g in [0, 1]: where
// g < 1 the cross term (1 - g) Theta_tilde^T Y^T e is no longer cancelled in dV/dt, so they
// freeze the estimates where the error is noise or the regressor is not excited, and the
// boundedness of Theta_hat rests on the leakage or the projection (hence the recommended
// profile combines them). The internal model (20) is not gated: it is the loop's integral
// action.
//
// Estimates are ODE state owned by the caller (the simulator integrates them with the plant);
// this class holds only immutable parameters and their precomputed inverses.
#pragma once

#include <limits>

#include "nhtrack/control/velocity_controller.hpp"
#include "nhtrack/core/types.hpp"

namespace nhtrack {

constexpr int kMaxParams = 4;  // (M, I, b_v, b_w), or (M, I, c, d) with wheel friction

enum class Leakage { kNone, kSigma, kEModification };

struct WheelFrictionModel {
  bool enabled = false;
  real sign_smoothing_rad_per_s = 0.1;  // omega_s > 0
};

struct RobustAdaptation {
  Leakage leakage = Leakage::kNone;
  real sigma_per_s = 0.0;         // leakage sigma [1/s]
  real e_modification_per_m = 0.0;  // leakage e_modification sigma_e [1/m]
  // nominal estimate the leakage pulls toward; NaN = not given (required with leakage)
  Vec4 theta0 = Vec4::Constant(std::numeric_limits<real>::quiet_NaN());
  real dead_zone_m_per_s = 0.0;   // d0 on |e|_w; 0 = off
  Vec2 excitation_threshold = Vec2::Zero();  // (a_v [m/s^2], a_w [rad/s^2]); 0 = off
  // sampled-data loop only: dx2*/dt is taken along a first-order low-pass of the measured
  // velocity, read BEFORE the current sample enters it, so that its noise is not the noise
  // of the current e (0 = along the measured velocity, the paper's choice)
  real regressor_velocity_time_constant_s = 0.0;
  bool any() const {
    return leakage != Leakage::kNone || dead_zone_m_per_s > 0.0 ||
           (excitation_threshold.array() > 0.0).any() || regressor_velocity_time_constant_s > 0.0;
  }
};

// torque_controller.estimator (include/nhtrack/control/estimator.hpp, docs/derivation.md section 19)
enum class EstimatorType { kGradient, kComposite, kLeastSquares };
const char* to_string(EstimatorType t);  // gradient, composite, least_squares

// As given (NaN = derive the default).
struct EstimatorParams {
  EstimatorType type = EstimatorType::kGradient;
  real filter_time_constant_s = std::numeric_limits<real>::quiet_NaN();
  real prediction_gain_s_per_kg = std::numeric_limits<real>::quiet_NaN();         // kappa_v
  real prediction_gain_yaw_s_per_kg_m2 = std::numeric_limits<real>::quiet_NaN();  // kappa_w
  real forgetting_rate_per_s = std::numeric_limits<real>::quiet_NaN();
  real initial_information_s = std::numeric_limits<real>::quiet_NaN();
  real max_gain_ratio = std::numeric_limits<real>::quiet_NaN();
  // excitation and uncertainty (composite, least_squares; estimator.hpp)
  real identification_window_s = std::numeric_limits<real>::quiet_NaN();
  real min_excitation = std::numeric_limits<real>::quiet_NaN();
  // the actuator's lag plus the latency, as one first-order lag (estimator.hpp) [s]; NaN = 0
  real torque_lag_s = std::numeric_limits<real>::quiet_NaN();
  int hold_unexcited = -1;  // -1 = the default (true), 0 false, 1 true
};

struct AdaptiveTorqueParams {
  bool adaptive = true;
  bool model_friction = false;  // p = 4 if true, else p = 2
  Mat2 kp = (Mat2() << 10.0, 0.0, 0.0, 8.0).finished();  // diag(k2 [N s/m], k3 [N m s])
  Mat4 gamma = Mat4::Identity();  // only the leading p x p block is used
  // internal model (20): size q = internal_model_size (1-4), blocks beyond q padded
  int internal_model_size = 3;
  Mat4 p = Mat4::Identity();  // beyond q: identity
  Mat4 e = (Mat4() << 0.0, 3.0, 0.0, 0.0, -3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
               .finished();  // beyond q: 0
  Mat24 f = (Mat24() << 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0).finished();  // beyond q: 0
  Vec4 theta_hat0 = Vec4::Zero();  // entries beyond p must be 0
  Vec4 tau_m_hat0 = Vec4::Zero();  // entries beyond q must be 0
  // gains as a loop bandwidth: 0 = off (K_p = kp); > 0 needs both nominals > 0
  real bandwidth_rad_per_s = 0.0;
  // d [m]: the centre of mass ahead of the axle midpoint the controller assumes (C(x2) in Y,
  // above); 0 = no C term (the paper's model). Finite; 0 with estimator composite/least_squares.
  real com_offset_m = 0.0;
  real nominal_mass_kg = std::numeric_limits<real>::quiet_NaN();            // NaN = not given
  real nominal_yaw_inertia_kg_m2 = std::numeric_limits<real>::quiet_NaN();  // NaN = not given
  // projection of (19) onto [min, max] boxes for M_hat [kg] and I_hat [kg m^2]; NaN = not given
  bool projection = false;
  Vec2 projection_mass_kg = Vec2::Constant(std::numeric_limits<real>::quiet_NaN());
  Vec2 projection_yaw_inertia_kg_m2 = Vec2::Constant(std::numeric_limits<real>::quiet_NaN());

  WheelFrictionModel wheel_friction;
  RobustAdaptation robust;
  EstimatorParams estimator;  // gradient (19) by default
  // `auto` in the scenario (derived_settings.hpp, with_derived): gamma from the regressor's
  // scale at adaptation_frequency_rad_per_s; the gate's thresholds from the torque limit; the
  // regressor velocity's low-pass from the rate. false: as given.
  bool gamma_auto = false;
  real adaptation_frequency_rad_per_s = std::numeric_limits<real>::quiet_NaN();  // NaN = 3
  bool excitation_threshold_auto = false;
  bool regressor_velocity_time_constant_auto = false;
  // the geometry the controller assumes (the scenario's robot.wheel_radius_m, half_track_m),
  // set by with_geometry; needed by wheel_friction, the dead zone and e_modification
  real wheel_radius_m = std::numeric_limits<real>::quiet_NaN();
  real half_track_m = std::numeric_limits<real>::quiet_NaN();

  int num_params() const { return model_friction || wheel_friction.enabled ? 4 : 2; }
  int q() const { return internal_model_size; }
  // Sets q and the q x q, 2 x q, q entries of E, F, P, tau_m_hat0 (padding the rest); the
  // sizes must agree (q = e.rows() = e.cols() in 1..4), else InvalidInput on the field.
  void set_internal_model(const MatX& e, const MatX& f,
                          const MatX& p, const VecX& tau_m_hat0,
                          const char* prefix = "torque_controller");
  // K_p actually used: omega diag(M_nominal, I_nominal) with a bandwidth, else kp.
  Mat2 effective_kp() const;
  // The projection boxes and the leakage's theta0 actually used: as given, else derived from
  // the nominals (what the controller may know, never the plant's robot.*):
  //   box of M_hat  [M_nom / 3, 3 M_nom] [kg],   box of I_hat  [I_nom / 3, 3 I_nom] [kg m^2],
  //   theta0 = (M_nom, I_nom, 0, 0) (no friction as the nominal),
  // NaN where neither is given.
  Vec2 effective_projection_mass_kg() const;
  Vec2 effective_projection_yaw_inertia_kg_m2() const;
  Vec4 effective_theta0() const;
  // Throws InvalidInput unless all entries are finite, K_p, Gamma (p x p block) and P are
  // symmetric positive definite, P E + E^T P is negative semidefinite, the bandwidth and
  // nominals are given together (both nominals > 0 when the bandwidth is > 0, none without
  // it), and with projection: both boxes given with min < max, Theta_hat(0) inside them, and
  // Gamma not coupling M or I with another parameter; wheel friction not combined with
  // model_friction, with omega_s > 0; the geometry set (with_geometry) where needed; robust: rates and
  // thresholds finite and >= 0, theta0 given (p entries) with a leakage; com_offset_m finite
  // (and 0 with the composite and least-squares estimators).
  void validate(const char* prefix = "torque_controller") const;
  // A copy with wheel_friction's geometry set from the robot the controller assumes.
  AdaptiveTorqueParams with_geometry(real wheel_radius_m, real half_track_m) const;
  // A copy with the `auto` settings derived (derived_settings.hpp) from the nominals, the
  // geometry (with_geometry first), the wheel torque limit L [N m] (inf: none) and the control
  // rate [Hz] (0: the continuous-time loop); the flags are then false. InvalidInput
  // "PREFIX.KEY: auto: rule" when what a setting needs is missing.
  void with_derived(real wheel_torque_limit_n_m, real rate_hz, AdaptiveTorqueParams& out,
                    const char* prefix = "torque_controller") const;
};

struct TorqueOutput {
  Vec2 tau_bar = Vec2::Zero();         // (18)
  Vec4 theta_hat_dot = Vec4::Zero();   // (19), zero beyond p and when not adaptive
  Vec4 tau_m_hat_dot = Vec4::Zero();   // (20), zero beyond q and when not adaptive
};

class AdaptiveTorqueController {
 public:
  explicit AdaptiveTorqueController(const AdaptiveTorqueParams& p);
  const AdaptiveTorqueParams& params() const { return p_; }
  int num_params() const { return p_.num_params(); }

  // Regressor Y(x2, x2*, dx2*/dt) (2 x 4; zero columns beyond p); x2 enters the friction
  // columns (model_friction) and the C(x2) terms of the M column (com_offset_m).
  Mat24 regressor(const Velocity& x2, const VelocityCommand& cmd) const;

  // with_rates = false computes tau_bar (18) only and leaves out's rates as they are (an
  // observation of the loop does not need them).
  void compute(const Velocity& x2, const VelocityCommand& cmd, const Vec4& theta_hat,
               const Vec4& tau_m_hat, TorqueOutput& out, bool with_rates = true) const;

  // Estimator rates (19) (projected if enabled) and (20) for a given error and regressor.
  void rates(const Mat24& y, const Vec2& e, const Vec4& theta_hat, const Vec4& tau_m_hat,
             Vec4& theta_hat_dot, Vec4& tau_m_hat_dot) const;

  // With projection: clamps M_hat and I_hat into their boxes (for a discrete update such as
  // a sampled-data Euler step). Without projection: leaves theta_hat unchanged.
  void clamp_to_box(Vec4& theta_hat) const;
  // With projection: zeroes an outward rate of M_hat or I_hat on (or beyond) a face of the box.
  void project_rate(const Vec4& theta_hat, Vec4& theta_hat_dot) const;
  // Gamma^{-1} of the p x p block (zero elsewhere).
  const Mat4& gamma_inv() const { return gamma_inv_; }

  const Mat2& kp() const { return kp_; }  // K_p in use
  // false when a parameter check failed in a build without exceptions (ErrorCapture has the
  // message); with exceptions the constructor throws instead
  bool valid() const { return valid_; }

 private:
  AdaptiveTorqueParams p_;
  bool valid_ = true;
  Mat2 kp_;  // effective_kp()
  int np_ = 2;
  bool robust_ = false;  // a dead zone, a gate or a leakage is on
  Vec4 lo_ = Vec4::Constant(-std::numeric_limits<real>::infinity());  // box (projection)
  Vec4 hi_ = Vec4::Constant(std::numeric_limits<real>::infinity());
  Vec4 theta0_ = Vec4::Zero();  // the leakage's theta0 in use (effective_theta0)
  Mat4 gamma_inv_;  // inverse of the p x p block, zero elsewhere
  Eigen::Matrix<real, 4, 2> p_inv_ft_;  // P^{-1} F^T (q x q block; zero rows beyond q)
};

}  // namespace nhtrack
