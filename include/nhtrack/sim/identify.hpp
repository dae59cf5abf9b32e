// Identification of the robot's mass, yaw inertia and wheel friction from a log
// (`nhtrack identify`, docs/identify.md), by least squares on the model's regressor, from
// filtered signals (never from differentiated noise).
//
// Model. The plant (6) with the wheel friction of the actuator (include/nhtrack/sensing/
// actuator.hpp) and of the regressor's WheelFrictionModel (include/nhtrack/control/
// adaptive_torque.hpp): the same Coulomb level c [N m] and viscous coefficient d [N m s] at each
// wheel. With r the wheel radius [m], R the half track [m], s_R = +1, s_L = -1,
//   omega_j = (v + s_j R w) / r                                    wheel speed [rad/s]
//   M dv/dt = (tau_R + tau_L - f_R - f_L) / r,   I dw/dt = R (tau_R - tau_L - f_R + f_L) / r,
//   f_j     = c tanh(omega_j / omega_s) + d omega_j                [N m]
// (omega_s [rad/s] the sign's smoothing speed, the regressor's sign_smoothing_rad_per_s), and so,
// solved for each wheel's torque [N m],
//   tau_j = (r/2) M dv/dt + s_j (r / (2R)) I dw/dt + c tanh(omega_j/omega_s) + d omega_j
//         = phi_j^T Theta,   Theta = (M [kg], I [kg m^2], c [N m], d [N m s]),
//   phi_j = ((r/2) dv/dt [m^2/s^2 = N m/kg], s_j (r/(2R)) dw/dt [1/s^2 = N m/(kg m^2)],
//            tanh(omega_j/omega_s) [1], omega_j [rad/s]),
// with dv/dt = r (domega_R/dt + domega_L/dt) / 2 and dw/dt = r (domega_R/dt - domega_L/dt) / (2R).
//
// Filter. Every signal is passed through the same stable low-pass
//   L(s) = 1 / (tau_f s + 1)^2        (tau_f = filter_time_constant_s [s])
// and the relation above, linear in Theta, holds for the filtered signals, with the derivative
// appearing as s L(s) applied to the wheel speed: s L = L1 S with L1 = 1/(tau_f s + 1) and
// S = s L1, and S x = (x - L1 x) / tau_f needs no difference of noisy samples. From wheel angles
// phi_j [rad] (omega_j = dphi_j/dt), L omega_j = L1 S phi_j and s L omega_j = S S phi_j: the
// second order of L is what lets angles in. L1 is applied to the samples exactly for their
// cubic interpolant (through the four nearest samples), so the filtered relation holds to
// O(h^4) on a smooth log of sample step h. The first 20 tau_f of the log are skipped (the
// filters start at the first sample; their transient decays below 20^1 e^-20 = 4e-8).
//
// Fit. Two rows a sample (right and left wheel), columns scaled to unit RMS, solved by
// Householder QR (never by inverting Phi^T Phi). The residual e = y - Phi Theta_hat; the plain
// covariance sigma^2 (Phi^T Phi)^{-1}, sigma^2 = e^T e / (n - 4), assumes white residuals. The
// filtered residuals are not white (L correlates them over a few tau_f, and model error such as
// actuator lag is coloured), so the reported sd is the Newey-West (Bartlett kernel) estimate
//   Cov = (Phi^T Phi)^{-1} [ sum_{|l| <= m} (1 - |l|/(m+1)) sum_k g_k g_{k+l}^T ] (Phi^T Phi)^{-1},
//   g_k = sum over the sample's two rows of phi e,   m = ceil(20 tau_f / h) lags,
// which stays consistent for residuals correlated over less than m samples. Both are reported.
//
// Determination. A parameter is not determined when its sd exceeds max_relative_sd times
// max(|estimate|, floor) (floors: none for M and I; 5 % of the RMS wheel torque for c, and
// that over the RMS wheel speed for d), or, for M and I, when the estimate is not positive:
// identify() then throws InvalidInput naming it and saying what the log lacks.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace nhtrack {

// A log: time and wheel torques, and either the wheel speeds or the wheel angles.
struct IdentifyLog {
  std::string source;          // the file, for messages
  std::vector<double> t_s;     // strictly increasing [s]
  std::vector<double> tau_right_n_m, tau_left_n_m;  // wheel torques applied [N m]
  bool wheel_angles = false;   // false: right/left are wheel speeds [rad/s]; true: angles [rad]
  std::vector<double> right, left;
};

struct IdentifyOptions {
  double wheel_radius_m = 0.0;          // r > 0 [m] (required)
  double half_track_m = 0.0;            // R > 0 [m] (required)
  double filter_time_constant_s = 0.0;  // tau_f [s]; 0 = auto, max(10 h, 0.1 s), h the median step
  // omega_s [rad/s], WheelFrictionModel's default (docs/identify.md measures 0.01 too)
  double sign_smoothing_rad_per_s = 0.1;
  // The torque at the wheel from the logged one (docs/identify.md):
  //   held: the logged value is held until the next row (a command under a zero-order hold; nhtrack's
  //   trace.csv); else it is the torque at that instant, interpolated by the cubic;
  //   latency [s]: it acts that much later; lag T [s]: through T dtau_a/dt = tau - tau_a.
  // The held, delayed and lagged torque is evaluated exactly at the rows.
  bool torque_held = true;
  double torque_latency_s = 0.0;
  double torque_lag_s = 0.0;
  double max_relative_sd = 0.1;         // the determination threshold (above)
  // a wheel's row is left out of the fit within 8 tau_f after its speed was below this [rad/s]
  // (stiction: a wheel at rest holds any torque below c, not c tanh(0) = 0); 0 = every row
  double stiction_speed_rad_per_s = 0.3;
  // Throws InvalidInput (fields identify.* and robot.*) unless r, R > 0, omega_s > 0,
  // tau_f >= 0, latency and lag within [0, 1] s, 0 < max_relative_sd, all finite.
  void validate() const;
};

struct IdentifiedParameter {
  double value = 0.0;
  double sd = 0.0;        // Newey-West (reported)
  double sd_white = 0.0;  // assuming white residuals (smaller; for comparison)
};

struct IdentifyResult {
  // mass_kg, yaw_inertia_kg_m2, coulomb_friction_n_m, viscous_friction_n_m_s
  std::array<IdentifiedParameter, 4> params;
  static constexpr std::array<const char*, 4> kNames = {
      "mass_kg", "yaw_inertia_kg_m2", "coulomb_friction_n_m", "viscous_friction_n_m_s"};
  long samples_used = 0;            // time samples in the fit (two rows each)
  long rows_used = 0;               // of their rows, those not left out (stiction_speed)
  double t_first_s = 0.0, t_last_s = 0.0;  // the fitted span
  double filter_time_constant_s = 0.0;     // tau_f used
  double sample_step_s = 0.0;              // median h
  int newey_west_lags = 0;
  double residual_rms_n_m = 0.0;
  double torque_rms_n_m = 0.0;             // RMS of the filtered wheel torques
  // of the information matrix Phi^T Phi / n with Phi's columns scaled to unit RMS
  double min_eigenvalue = 0.0;
  double condition_number = 0.0;
  double max_abs_dv_dt_m_per_s2 = 0.0;     // the filtered accelerations' peaks
  double max_abs_dw_dt_rad_per_s2 = 0.0;
  double min_wheel_speed_rad_per_s = 0.0, max_wheel_speed_rad_per_s = 0.0;  // filtered
  bool wheel_angles = false;
  IdentifyOptions options;
};

// Reads a log CSV: a header naming the columns, then rows of numbers. Required: t_s,
// tau_right_n_m, tau_left_n_m, and v_m_per_s, w_rad_per_s (wheel speeds from them with r, R) or
// phi_right_rad, phi_left_rad (wheel angles); with both, the velocities unless
// use_wheel_angles. Other columns are ignored (trace.csv's). Errors: FILE:LINE:COL: FIELD:
// VALUE: rule (InvalidInput).
IdentifyLog read_identify_log(const std::string& path, const IdentifyOptions& opt,
                              bool use_wheel_angles = false);

// The fit (above). Throws InvalidInput for a log too short or a parameter not determined.
IdentifyResult identify(const IdentifyLog& log, const IdentifyOptions& opt);

// The first-order filter L1 = 1/(tau s + 1) applied exactly to the cubic interpolant of x on
// the grid t (y(t_0) = x_0), and S x = (x - L1 x) / tau. Exposed for tests.
std::vector<double> low_pass(const std::vector<double>& t, const std::vector<double>& x, double tau);

// identified.json and identified.yaml (docs/identify.md)
std::string identified_json(const IdentifyResult& r);
std::string identified_yaml(const IdentifyResult& r);

}  // namespace nhtrack
