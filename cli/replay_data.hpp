// What the replays (replay.html, compare.html, nhtrack animate) show of a finished run, read
// from its trace.csv and summary.json (and, for a MuJoCo run, trace_ideal.csv).
//
// Columns read from trace.csv, by header name (src/io/output.cpp):
//   t_s; pose x_m, y_m, theta_rad; reference x_r_m, y_r_m, theta_r_rad; robot-frame error
//   x_e_m, y_e_m, theta_e_rad (eq. 9, theta_e wrapped to (-pi, pi]); wheel torques
//   tau_right_n_m, tau_left_n_m (eq. 22); estimates M_hat_kg, I_hat_kg_m2; and, when the
//   header has all three (a run with sensing on, or an own loop's write_run), the pose the
//   controller believed x_believed_m, y_believed_m, theta_believed_rad.
// Fields read from summary.json: scenario, outcome, message, t_end, final_error.theta_e,
// convergence.{final_position_error_m, position_tolerance_m}, peak_abs_wheel_torque.{right,
// left}, obstacles and min_clearance_m (when the run had obstacles), plant.{type,
// effective_mass_kg, effective_yaw_inertia_kg_m2, wheel_radius_m, half_track_m}, warnings.
// A missing or malformed one is bad input (InvalidInput "FILE:LINE:COL: FIELD: VALUE: rule");
// nothing is defaulted.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace nhtrack::cli {

// One robot's time series, on its trace's output grid (t strictly increasing).
struct ReplayTrack {
  std::vector<double> t_s, x_m, y_m, theta_rad;        // pose
  std::vector<double> x_r_m, y_r_m, theta_r_rad;       // reference pose
  std::vector<double> x_e_m, y_e_m, theta_e_rad;       // error (9)
  std::vector<double> tau_right_n_m, tau_left_n_m;     // wheel torques (22)
  std::vector<double> m_hat_kg, i_hat_kg_m2;           // estimates
  // their standard deviations (optional columns sd_M_hat_kg, sd_I_hat_kg_m2, both or none;
  // +inf where not excited), for the +-2 sd band
  std::vector<double> sd_m_hat_kg, sd_i_hat_kg_m2;
  // the pose the controller read (empty when the trace has no believed columns)
  std::vector<double> x_believed_m, y_believed_m, theta_believed_rad;
  std::size_t size() const { return t_s.size(); }
  bool has_believed() const { return !x_believed_m.empty(); }
  // Keeps rows 0, k, 2k, ... and always the last one.
  void decimate(std::size_t k);
};

// A finished run as the replays show it.
struct ReplayRun {
  std::string label;         // legend text: the run directory's name, or "robot"
  std::string scenario;
  std::string outcome;       // converged, not_converged, diverged
  std::string outcome_line;  // as on the terminal (outcome_line() of the library)
  std::vector<std::string> warnings;  // "code: message"
  std::string plant_type;             // ideal, mujoco
  double t_end_s = 0.0;
  double position_tolerance_m = 0.0;  // the goal's
  // the run's peak |wheel torque| over every integration step (summary.json
  // peak_abs_wheel_torque); the trace's samples may miss it
  double peak_abs_wheel_torque_n_m = 0.0;
  // the scenario's obstacles, world-frame polygons [m] (summary.json obstacles; empty without),
  // and the footprint's smallest clearance from them over the run [m] (NaN without)
  std::vector<std::vector<std::array<double, 2>>> obstacles;
  double min_clearance_m = 0.0;
  double true_mass_kg = 0.0;          // the plant's effective M and I (dashed in the plots)
  double true_inertia_kg_m2 = 0.0;
  double wheel_radius_m = 0.0;        // r, footprint
  double half_track_m = 0.0;          // R, footprint
  ReplayTrack track;
  // MuJoCo runs: the ideal model under the same controller (trace_ideal.csv), drawn as a
  // second ghost; empty otherwise
  ReplayTrack ideal;
};

// Reads trace.csv from trace_path; `trace_name` is the name messages use for it (the final
// name when trace_path is a staged temporary). Throws InvalidInput.
ReplayTrack read_trace_csv(const std::string& trace_path, const std::string& trace_name);

// Fills the summary fields of `run` from summary.json text. Throws InvalidInput naming
// `summary_name` and the field.
void read_summary_json(const std::string& text, const std::string& summary_name, ReplayRun& run);

// A run directory: DIR/trace.csv, DIR/summary.json, and DIR/trace_ideal.csv when the summary
// says the plant was MuJoCo and the file exists. `field` names the argument in messages
// (e.g. "RUN_DIR", "compare"). Throws InvalidInput when trace.csv or summary.json is missing.
ReplayRun load_run_dir(const std::string& dir, const std::string& field);

// The stride that keeps at most max_rows rows in total over the tracks (1: keep all).
std::size_t replay_stride(const std::vector<const ReplayTrack*>& tracks, std::size_t max_rows);

}  // namespace nhtrack::cli
