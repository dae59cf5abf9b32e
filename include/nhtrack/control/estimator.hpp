// The estimator of Theta = (M, I, friction...) (torque_controller.estimator; docs/derivation.md
// section 19). With the sampled-data loop (nhtrack::Controller) only.
//
//   gradient       the paper's (19): dTheta_hat/dt = -Gamma^{-1} Y^T e (with the robust
//                  options and the projection of adaptive_torque.hpp). The default.
//   composite      Slotine and Li (1989): the gradient term plus a prediction-error term,
//                    dTheta_hat/dt = -Gamma^{-1} (Y^T e + W^T K eps),  eps = W Theta_hat - tau_f,
//                  K = diag(kappa_v, kappa_w) weighs the force and the yaw-torque error
//   least_squares  Ioannou and Sun (1996) sections 4.3.6, 4.3.7: least squares with a
//                  bounded-gain forgetting, on the prediction error alone,
//                    dTheta_hat/dt = -P W^T N eps,
//                    dP/dt = beta P - P W^T N W P    while tr(P P0^{-1}) <= p rho, else -P W^T N W P
//
// The filtered model. The plant is Mbar dx2/dt + G(x2) = tau_bar + tau_bar_d, i.e.
// Y_a(dx2/dt) Theta + Y_0(x2) Theta = tau_bar + F tau_m + tau_l, with Y_a the acceleration
// columns and Y_0 the friction columns of the MEASURED motion. Through 1/(T s + 1) on both
// sides (T = filter_time_constant_s):
//   W = Y_a((x2 - x2_f)/T) + (Y_0(x2))_f,     tau_f = (tau_bar + F tau_m_hat)_f,
// since s/(T s + 1) x2 = (x2 - x2_f)/T: no derivative of a measured signal is taken. W Theta =
// tau_f up to the filtered load and the filters' initial transient. tau_bar is the torque the
// wheels were commanded (after the limit and the quantisation), held over the period; x2 and
// Y_0(x2) are interpolated linearly between samples. Both holds are exact for the first-order
// filter. With torque_lag_s = T_a > 0 the torque the model takes as applied is the command
// through the actuator's lag, z = tau_bar / (T_a s + 1) (a latency delta folded in:
// e^{-s delta} = 1 / (delta s + 1) + O((omega delta)^2), so T_a = lag + latency), while the
// internal model's F tau_m_hat acts at once: tau_f = (z + F tau_m_hat)_f. With c = tau_bar and
// m = F tau_m_hat held over a period of length h, the cascade is exact:
//   z(h)     = c + (z0 - c) e^{-h/T_a},
//   tau_f(h) = u + (f0 - u) e^{-h/T_s} + (z0 - c) T_a (e^{-h/T_a} - e^{-h/T_s}) / (T_a - T_s),
// u = c + m (the last factor's limit T_a -> T_s is (h / T_s) e^{-h/T_s}). Without it (T_a = 0)
// an unmodelled lag biases M_hat: the 3 kg robot of docs/robustness.md learns M 10 % high with
// 15 ms of latency and lag. N = diag(1, 1/R^2) weighs the yaw torque as a force at the wheel
// (R the half track), so that eps^T N eps is in N^2.
//
// Units and defaults (derived from what the controller knows: the nominal mass and inertia,
// or theta_hat0 when they are not given, the wheel torque limit L, the geometry, the rate):
//   T_s    filter_time_constant_s   [s]     max(20 / rate_hz, 0.2 s)
//   kappa_v  prediction_gain_s_per_kg        [s/kg]       1 / (T_s Gamma^{-1}_MM a0^2)
//   kappa_w  prediction_gain_yaw_s_per_kg_m2 [s/(kg m^2)] 1 / (T_s Gamma^{-1}_II alpha0^2)
//          a0 = 2 L / (r M_nom), alpha0 = 2 L R / (r I_nom), the accelerations at full torque:
//          at full-torque excitation the prediction term converges with the time constant T_s
//   tau0   initial_information_s    [s]     T_s: P0 = diag(1 / (tau0 |W0_i|_N^2)), the prior
//          weighs like tau0 seconds of full-torque data
//   T_a    torque_lag_s             [s]     0 (the command acts at once)
//   beta   forgetting_rate_per_s    [1/s]   0.01
//   rho    max_gain_ratio           [1]     1: forgetting stops where tr(P P0^{-1}) = p rho
// Without a finite torque limit, a0 = 10 m/s^2 and alpha0 = 10 rad/s^2. The scale of the
// friction columns: 1 m/s, 1 rad/s and a smooth sign of 1.
//
// Excitation and uncertainty (docs/derivation.md section 20). With s_i = |W0_i|_N the column
// scales above (S = diag(s)), the windowed information matrix and its residual-weighted form
//   J(t) = integral of e^-(t - t')/T_w W^T N W dt'                   [N^2 s / Theta^2]
//   G(t) = integral of e^-2(t - t')/T_w W^T N diag(eps^2) N W dt'    [N^4 s / Theta^2]
// (eps the a-priori error) are advanced once per sample, W and eps held over the period. The
// normalised means
//   Jc = S^-1 J S^-1 / T_w = V diag(lambda) V^T,   Gc = S^-1 G S^-1 / T_w      [1], [N^2]
// is 1 along a parameter excited as at full torque all the time. A direction is excited when
// lambda_k >= e_min^2 (the RMS of W along it at least e_min of its full-torque value), and a
// parameter when at least half of its unit vector lies in the excited directions. The
// standard deviation of an excited parameter is that of the weighted least-squares estimate
// from the window's data, Theta_w = J^-1 integral e^-(t - t')/T_w W^T N tau_f dt' (the sandwich
// J^-1 (2 T_s G) J^-1, each channel with its own noise; G's weight is squared), the residual
// being correlated over the filter's T_s (its autocorrelation integrates to 2 T_s times its
// variance):
//   sd_i = sqrt(2 T_s [C Gc C]_ii / T_w) / s_i,   C = V_e diag(1/lambda_e) V_e^T   [units of Theta_i]
// (an upper bound while Theta_hat still moves: eps then holds W (Theta_hat - Theta) too); it is
// +inf for a parameter not excited. hold_unexcited projects each change of Theta_hat onto the
// excited directions, Delta Theta <- S^-1 V_e V_e^T S Delta Theta, so that the estimates hold
// still where the data says nothing, with no leakage toward a guess.
//   T_w    identification_window_s  [s]  10
//   e_min  min_excitation           [1]  0.02
//          hold_unexcited                true
#pragma once

#include <limits>

#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/core/types.hpp"

namespace nhtrack {

// The values in use (every default derived).
struct ResolvedEstimator {
  EstimatorType type = EstimatorType::kGradient;
  real filter_time_constant_s = 0.0;
  real torque_lag_s = 0.0;  // T_a, 0 = none
  Vec2 prediction_gain = Vec2::Zero();  // (kappa_v [s/kg], kappa_w [s/(kg m^2)])
  real forgetting_rate_per_s = 0.0;
  real initial_information_s = 0.0;
  real max_gain_ratio = 1.0;
  Vec4 p0_diagonal = Vec4::Zero();  // P0 (zero beyond p)
  Vec2 weight = Vec2::Ones();        // N = diag(1, 1/R^2)
  Vec4 column_scale = Vec4::Ones();  // s_i = |W0_i|_N (one beyond p)
  real identification_window_s = 0.0;
  real min_excitation = 0.0;
  bool hold_unexcited = false;
};

// The regressor's column scales at full torque (derived_settings.hpp): a0 [m/s^2], alpha0
// [rad/s^2] and s_i^2 unweighted (zero beyond p); m_n, i_n > 0 and the geometry set.
struct FullTorqueScales {
  real a0 = 0.0, alpha0 = 0.0;
  Vec4 sq = Vec4::Zero();
};
FullTorqueScales full_torque_scales(const AdaptiveTorqueParams& p, real wheel_torque_limit_n_m, real m_n,
                                    real i_n);

// The defaults derived (see above); InvalidInput "PREFIX.estimator.KEY: VALUE: rule" for a
// value given out of range or a scale that cannot be derived (no nominal and theta_hat0's M or
// I not > 0). p holds the geometry (with_geometry).
void resolve_estimator(const AdaptiveTorqueParams& p, real rate_hz, real wheel_torque_limit_n_m,
                       ResolvedEstimator& out, const char* prefix = "torque_controller");

// The estimator's state (in ControllerState).
struct EstimatorState {
  Vec2 velocity_filtered = Vec2::Zero();  // x2_f (v [m/s], w [rad/s])
  Vec2 torque_filtered = Vec2::Zero();    // tau_f (force [N], yaw torque [N m])
  Mat24 friction_filtered = Mat24::Zero();  // (Y_0(x2))_f
  Vec2 torque_last = Vec2::Zero();        // tau_bar + F tau_m_hat of the last sample, held
  // torque_lag_s > 0: c = tau_bar of the last sample, held, and z, the command through the lag
  Vec2 command_last = Vec2::Zero();
  Vec2 torque_applied = Vec2::Zero();
  Mat4 gain = Mat4::Zero();               // P (least squares; zero beyond p)
  Mat4 information = Mat4::Zero();        // J, windowed (zero beyond p)
  Mat4 residual_information = Mat4::Zero();  // G, windowed (zero beyond p)
};

// What the window's data says about Theta (composite, least_squares), every update.
struct Identification {
  bool available = false;     // false with the gradient estimator or no adaptation
  real min_eigenvalue = 0.0;  // the smallest lambda of Jc [1]
  Vec4 sd = Vec4::Constant(std::numeric_limits<real>::quiet_NaN());  // +inf: not excited
  unsigned excited = 0;       // bit i: parameter i excited
  Mat4 hold = Mat4::Identity();  // S^-1 V_e V_e^T S (identity without hold_unexcited)
};

// Y_0(x2): the friction columns of the measured motion (zero acceleration columns).
// measured_regressor: Y_0(x2) with, when torque_controller.com_offset_m = d is not 0, the
// centre-of-mass term in the mass column, (-d w^2, d v w) (docs/derivation.md section 13): the
// part of the model that depends on the velocities alone, filtered as (Y_0)_f.
Mat24 friction_regressor(const AdaptiveTorqueParams& p, const Velocity& x2);
Mat24 measured_regressor(const AdaptiveTorqueParams& p, const Velocity& x2);
// W of the filter states and the current velocity.
Mat24 filtered_regressor(const EstimatorState& s, const Velocity& x2, real time_constant_s);
// Advances the filters over h [s] to the sample (x2_k, Y_0(x2_k)); decay = exp(-h / T).
// With lag_s = T_a > 0 the held torque passes the lag first (above); lag_decay = exp(-h / T_a).
void advance_filters(EstimatorState& s, const Velocity& x2_last, const Mat24& y0_last,
                     const Velocity& x2, const Mat24& y0, real h, real time_constant_s, real decay,
                     real lag_s = 0.0, real lag_decay = 0.0);
// The composite term -Gamma^{-1} W^T K eps (gamma_inv: the inverse of Gamma's p x p block,
// zero elsewhere).
Vec4 composite_rate(const ResolvedEstimator& r, const Mat4& gamma_inv, const Mat24& w, const Vec2& eps);
// J and rho advanced over h [s] with W and the a-priori error eps held; decay = exp(-h / T_w).
void advance_information(const ResolvedEstimator& r, int np, const Mat24& w, const Vec2& eps, real decay,
                         EstimatorState& s);
// The excitation, the standard deviations and the hold projector of the state's J and rho.
void identify(const ResolvedEstimator& r, int np, const EstimatorState& s, Identification& out);
// One least-squares step over h [s] with W and tau_f held (exact for beta = 0: P^{-1} gains
// h W^T N W and Theta_hat is the weighted least-squares solution), the forgetting bounded so
// that tr(P P0^{-1}) <= p rho. np = the number of parameters.
void least_squares_step(const ResolvedEstimator& r, int np, const Mat24& w, const Vec2& tau_f, real h,
                        Mat4& p, Vec4& theta_hat, const Mat4& hold = Mat4::Identity());

}  // namespace nhtrack
