// Simulation of a scenario: integrates the closed-loop ODE (integrator.hpp) and records a
// trace on a fixed output grid and a summary.
//
// Integrators:
//   dop853  adaptive Dormand-Prince 8(5,3) with 7th-order dense output (dop853.hpp), the
//           default. The RMS norm of the error estimate scaled by atol + rtol max(|s_i|,
//           |s_new,i|) is held below 1. Output-grid points are interpolated with the dense
//           output.
//   dopri5  adaptive Dormand-Prince 5(4) with dense output (odeint's runge_kutta_dopri5 in a
//           controlled dense-output stepper). Local error per component i is held below
//           atol + rtol (|s_i| + dt |ds_i/dt|). Output-grid points are interpolated with the
//           method's dense output.
//   rk4     classical Runge-Kutta, fixed step h; a grid point between steps is reached by an
//           extra RK4 step of the remaining length from the last step (the main trajectory
//           is not disturbed).
// Breakpoints: each reference piece is integrated on its own interval [t_k, t_{k+1}]; the
// stepper is restarted at t_{k+1} with the exact end state. No step crosses a breakpoint.
// The velocity controller's own time switches (ClosedLoop::controller_breakpoints: the
// hand-over's blend start and end) cut the intervals the same way.
// Peaks of |tau_bar| and |wheel torque| are taken at every accepted step end (both sides of a
// breakpoint) and at every grid point; within a step, the largest sample of each, when no
// earlier sample of the run was larger, is refined by a golden-section search of the dense
// output between its neighbouring samples (src/sim/step_peaks.hpp), so that a peak does not
// depend on where the integrator stepped.
// Observables are computed once per sample time: a step end reuses the stepper's last
// evaluation there (FSAL), a grid point at a step end shares it, and a grid point inside a step
// is evaluated on the dense output (its disturbance only when a trace is recorded).
// A non-finite state or output stops the run with Status::kDiverged; the trace keeps what
// was recorded up to there, and the message names the time and the quantity.
//
// Outcome: besides the numerical status, every run is judged against the scenario's goal
// (GoalSpec in scenario.hpp): converged, not_converged or diverged (the run did not reach
// its end: status diverged or step_limit), with warnings for saturation, tipping,
// implausible torques and negative estimates.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "nhtrack/core/error.hpp"
#include "nhtrack/core/large_page_allocator.hpp"
#include "nhtrack/sim/closed_loop.hpp"

namespace nhtrack {

struct TraceRow {
  double t = 0.0;
  Pose pose;
  ReferenceSample ref;
  TrackingError error;  // theta_e continuous; wrap_angle() it for reporting
  Velocity x2;
  VelocityCommand cmd;
  Vec2 tau_bar = Vec2::Zero();
  WheelTorques wheels;
  Vec4 theta_hat = Vec4::Zero();
  Vec4 tau_m_hat = Vec4::Zero();  // entries beyond q are 0
  Vec2 tau_d = Vec2::Zero();
  bool saturated = false;  // a wheel torque was clamped at this instant
  Pose believed;           // the pose the controller read (= pose unless sensing is on)
  // composite and least_squares: the estimates' standard deviations (+inf: not excited; NaN
  // otherwise), written as trace.csv's sd_* columns (control/estimator.hpp)
  Vec4 theta_sd = Vec4::Constant(std::numeric_limits<double>::quiet_NaN());
};

struct ErrorTriple {
  double x_e = 0.0, y_e = 0.0, theta_e = 0.0;
};

struct IntegratorStats {
  std::string name;
  double rtol = 0.0, atol = 0.0, step_s = 0.0;
  long steps = 0;      // accepted steps
  long rhs_evals = 0;  // right-hand-side evaluations by the integrator
  long dense_rhs_evals = 0;  // of those, for the dense output (dop853: 3 per step used)
};

// What the run learned about the plant it drove.
struct PlantInfo {
  std::string type = "ideal";  // ideal | mujoco
  std::string model;           // MJCF path (mujoco)
  double effective_mass_kg = 0.0;          // M of the reduced model the plant behaves like
  double effective_yaw_inertia_kg_m2 = 0.0;
  double total_mass_kg = 0.0;
  double max_tilt_rad = 0.0;               // mujoco: max |roll|, |pitch| of the chassis
  double torque_limit_n_m = 0.0;           // wheel torque limit applied (scenario and model)
  double timestep_s = 0.0;                 // mujoco: physics step used (divides the period)
  // wheel radius r and half track R (centre to wheel) of the robot driven [m]: the scenario's
  // robot.*, which a MuJoCo model must match (within 1e-6 relative); what a replay draws
  double wheel_radius_m = 0.0;
  double half_track_m = 0.0;
  // mujoco: first time [s] the chassis |roll| or |pitch| exceeded goal.max_tilt_rad; NaN if never
  double tipped_at_s = std::numeric_limits<double>::quiet_NaN();
};

// collided: the footprint met an obstacle (true pose; worse than not_converged)
enum class Outcome { kConverged, kNotConverged, kDiverged, kCollided };
const char* to_string(Outcome o);                  // converged, not_converged, diverged, collided
std::string outcome_words(Outcome o);              // converged, not converged, diverged, collided

struct RunWarning {
  std::string code;     // saturated, tipped, implausible_torque, estimate_negative, ... (GoalSpec)
  std::string message;  // one sentence with the numbers
};

// The goal's judgement window and what was seen in it (see GoalSpec).
struct Convergence {
  double window_start_s = 0.0;        // max(T - window_s, rest time if inside the window)
  double rest_time_s = std::numeric_limits<double>::infinity();  // reference at rest from
  bool window_reached = false;        // the run reached window_start_s
  double max_position_error_m = 0.0;  // max sqrt(x_e^2 + y_e^2) over the window's grid points
  double max_heading_error_rad = 0.0; // max |wrap(theta_e)| over the window's grid points
  double final_position_error_m = 0.0;  // sqrt(x_e^2 + y_e^2) at t_end
  double position_tolerance_m = 0.0;    // the goal judged against (copied by judge_outcome)
  double heading_tolerance_rad = 0.0;
};

struct Summary {
  std::string scenario;
  Status status = Status::kOk;
  std::string message;           // empty when ok
  double t_end = 0.0;            // last time reached
  ErrorTriple final_error;       // at t_end; theta_e wrapped to (-pi, pi]
  ErrorTriple max_abs_error_last_5s;  // over grid points with t >= duration - 5 s
  bool last_5s_reached = false;       // false: the run stopped before duration - 5 s (n/a)
  ErrorTriple rms_error;         // over all grid points
  Vec2 peak_abs_tau_bar = Vec2::Zero();
  WheelTorques peak_abs_wheel_torque;
  int num_params = 2;
  bool wheel_friction = false;  // Theta_hat[2], [3] are (c, d), not (b_v, b_w)
  int internal_model_size = 3;  // q: tau_m_hat has q entries (3 or fewer: 3 are written)
  Vec4 final_theta_hat = Vec4::Zero();
  Vec4 final_tau_m_hat = Vec4::Zero();  // entries beyond q are 0
  State final_state{};
  IntegratorStats integrator;
  double wall_time_s = 0.0;      // the simulation alone
  double control_rate_hz = 0.0;  // 0 = continuous
  // fraction of control evaluations with a clamped wheel torque (accepted steps and grid points
  // in continuous mode, samples in sampled-data mode)
  double saturated_fraction = 0.0;
  PlantInfo plant;
  // min over output-grid points of M_hat [kg] and I_hat [kg m^2]
  Vec2 min_theta_hat = Vec2::Zero();
  Convergence convergence;
  // Long-run figures (docs/sensing.md):
  //   estimate drift: least-squares slope of M_hat, I_hat over the output-grid points of the
  //   drift window [T - W, T], W = min(goal.drift_window_s, T/2), in units per hour;
  //   peak |wheel torque| over the control samples (grid points when continuous) of the
  //   judgement window; torque chatter: RMS over control samples of the change of each wheel
  //   torque from the previous sample [N m] (NaN when continuous); over the drift window: the
  //   peak |wheel torque| (control samples, grid points when continuous) and the RMS true
  //   position error over the grid points [m].
  double drift_window_start_s = 0.0;
  double drift_window_peak_wheel_torque_n_m = 0.0;
  double drift_window_rms_position_error_m = 0.0;
  Vec2 estimate_drift_per_h = Vec2::Zero();  // (kg/h, kg m^2/h)
  double peak_wheel_torque_window_n_m = 0.0;
  double torque_chatter_rms_n_m = std::numeric_limits<double>::quiet_NaN();
  // What the controller believed (sensing other than truth): its tracking error computed from
  // the measured pose; the outcome is judged on the true pose (convergence, final_error).
  bool sensed = false;
  ErrorTriple believed_rms_error;
  double believed_max_position_error_window_m = 0.0;
  double believed_final_position_error_m = 0.0;
  // Corridor and swing (src/sim/path_corridor.hpp; NaN when the reference never stops): the
  // largest distance of the true position from the planned path over the grid points while the
  // reference moves (t <= rest time) [m], and the largest |wrap(theta - theta_goal)| over the
  // grid points from the rest time on [rad].
  // Obstacles (collision.hpp; only with scenario obstacles): min clearance of the footprint at
  // the grid poses [m], first contact of the swept footprint [s] (NaN: none) and with which
  // obstacle (index into Scenario::obstacles, -1: none).
  bool has_obstacles = false;
  // the obstacles as polygons in the world frame [m] (vertices in order), for the replays
  std::vector<std::vector<std::array<double, 2>>> obstacles;
  double min_clearance_m = std::numeric_limits<double>::quiet_NaN();
  double collided_at_s = std::numeric_limits<double>::quiet_NaN();
  int collided_with = -1;
  // duration_s: auto: what it resolved to [s] (NaN when the scenario gave a number)
  double duration_s_resolved = std::numeric_limits<double>::quiet_NaN();
  double corridor_max_path_distance_m = std::numeric_limits<double>::quiet_NaN();
  double swing_max_heading_excursion_rad = std::numeric_limits<double>::quiet_NaN();
  // Excitation and uncertainty (torque_controller.estimator composite, least_squares; see
  // control/estimator.hpp): at t_end, the smallest eigenvalue of the normalised windowed
  // information matrix Jc [1] and each estimate's standard deviation (+inf: not excited), and
  // over the run the fraction of the control samples in which each parameter was excited.
  struct Identification {
    bool available = false;
    double window_s = 0.0;
    double min_excitation = 0.0;
    bool hold_unexcited = false;
    double min_eigenvalue = 0.0;
    Vec4 sd = Vec4::Constant(std::numeric_limits<double>::quiet_NaN());
    unsigned excited = 0;
    Vec4 excited_fraction = Vec4::Zero();
  } identification;
  Outcome outcome = Outcome::kConverged;
  std::vector<RunWarning> warnings;
};

// The name of Theta's entry i (0 <= i < s.num_params): mass_kg, yaw_inertia_kg_m2, then
// coulomb_friction_n_m, viscous_friction_n_m_s (wheel friction) or friction_v_n_s_per_m,
// friction_w_n_m_s (the paper's viscous terms).
inline const char* theta_name(const Summary& s, int i) {
  static const char* wheel[] = {"mass_kg", "yaw_inertia_kg_m2", "coulomb_friction_n_m", "viscous_friction_n_m_s"};
  static const char* paper[] = {"mass_kg", "yaw_inertia_kg_m2", "friction_v_n_s_per_m", "friction_w_n_m_s"};
  return (s.wheel_friction ? wheel : paper)[i];
}

// Sets s.outcome and s.warnings from the summary's numbers and the scenario's goal (and the
// scenario's own warnings below).
void judge_outcome(const Scenario& sc, Summary& s);
// What a valid scenario's settings contradict, before any run (nhtrack validate, and every
// run's warnings): nominal_outside_box when torque_controller.nominal_mass_kg or
// nominal_yaw_inertia_kg_m2, or robust.theta0's M or I, lies outside its own projection box
// (the estimate could never reach it; theta_hat0 outside its box is refused by validation).
std::vector<RunWarning> scenario_warnings(const Scenario& sc);
// One line for a terminal or a figure title, e.g.
// "parallel: not converged: 1.61 m and 0.114 rad from the reference at t = 40 s".
std::string outcome_line(const Summary& s);

struct SimOptions {
  bool record_trace = true;
};

// The trace's storage: a std::vector whose large buffers are backed by huge pages where the
// system allows (large_page_allocator.hpp), so that recording it costs few page faults.
using Trace = std::vector<TraceRow, LargePageAllocator<TraceRow>>;

struct SimResult {
  Summary summary;
  Trace trace;
};

// Continuous control (the paper's setting) unless sc.control.rate_hz > 0, which runs the
// sampled-data loop on the scenario's plant (ideal model or MuJoCo).
SimResult simulate(const Scenario& sc, const SimOptions& opt = {});

// The MJCF file a plant spec names ("shipped" = models/diffdrive.xml, searched in
// $NHTRACK_MODEL_DIR, the source tree and the install prefix). Throws InvalidInput if absent.
std::string resolve_model_path(const PlantSpec& p);
// Whether this build includes the MuJoCo plant.
bool have_mujoco();

}  // namespace nhtrack
