// A scenario: every setting of one simulation, as a plain struct with defaults.
//
// Defaults are the paper's common settings (M = 10 kg, I = 5 kg m^2, eps = 1/3, gamma = 0.5,
// t0 = 0, Gamma = I, P = I, r = 0.1 m, R = 0.25 m, zero initial estimates, the paper's
// disturbance). The io layer loads them in layers: defaults, then a YAML file, then overrides.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/controller.hpp"
#include "nhtrack/control/velocity_controller.hpp"
#include "nhtrack/disturbance/disturbance.hpp"
#include "nhtrack/model/footprint.hpp"
#include "nhtrack/model/robot.hpp"
#include "nhtrack/reference/expression.hpp"
#include "nhtrack/reference/reference.hpp"
#include "nhtrack/reference/samples.hpp"
#include "nhtrack/reference/maneuver.hpp"
#include "nhtrack/reference/obstacle_planner.hpp"
#include "nhtrack/reference/waypoints.hpp"
#include "nhtrack/sensing/actuator.hpp"
#include "nhtrack/sensing/sensing.hpp"

namespace nhtrack {

enum class ReferenceKind {
  kLine,
  kCircle,
  kGarage,
  kParallelParking,
  kFixedPose,
  kPiecewise,
  kExpression,
  kSamples,
  kWaypoints,
  kManeuver
};
const char* to_string(ReferenceKind k);

struct ReferenceSpec {
  ReferenceKind kind = ReferenceKind::kLine;
  LinePrimitive line{0.0, 0.0, kPi / 4.0, 10.0};          // kLine (paper Case 1)
  ArcPrimitive circle{0.0, 0.0, 5.0, 1.0, true, 0.0};     // kCircle
  ParallelPrimitive parallel{5.0, 4.0, 0.1};              // kParallelParking (Case 3)
  HoldPrimitive hold{0.0, 0.0, 0.0};                      // kFixedPose
  std::vector<Piece> pieces;                              // kPiecewise
  ExpressionSpec expression;                              // kExpression
  SamplesSpec samples;                                    // kSamples
  WaypointsSpec waypoints;                                // kWaypoints
  ManeuverSpec maneuver;                                  // kManeuver

  // Compiled forms of the three above, made when a scenario file is read (so that copies of a
  // scenario share them). build() compiles afresh when one is missing or no longer matches.
  std::shared_ptr<const ExpressionCurve> expression_curve;
  std::shared_ptr<const SampledCurve> samples_curve;
  std::shared_ptr<const WaypointPath> waypoints_path;
  // Keys the file and the overrides set for `kind`; a later change of type that would drop
  // one of them is rejected.
  std::vector<std::string> keys_set;

  // A maneuver without `start` needs the scenario's initial pose: use
  // Scenario::build_reference(), or build(start) with it. build() then throws InvalidInput.
  // With `space` (obstacles), a maneuver plans around them (obstacle_planner.hpp).
  Reference build(const PlanningSpace* space = nullptr) const;
  Reference build(const std::array<double, 3>& default_start,
                  const PlanningSpace* space = nullptr) const;
};

enum class VelocityControllerKind { kPaper, kKanayama, kPolar };
const char* to_string(VelocityControllerKind k);  // paper, kanayama, polar

// What follows the primary law (paper or kanayama) once the reference has come to rest.
//   none:  nothing; the primary law runs throughout (the paper's behaviour, bit for bit);
//          with velocity_controller.type polar this is the only meaning (polar is the law);
//   polar: hand-over to the polar parking law, blended in over handover.blend_s from
//          rest_time + handover.delay_s (velocity_controller.hpp).
enum class FinalApproach { kNone, kPolar };
const char* to_string(FinalApproach f);  // none, polar

struct VelocityControllerSpec {
  VelocityControllerKind kind = VelocityControllerKind::kPaper;
  PaperControllerParams paper;
  KanayamaControllerParams kanayama;
  PolarControllerParams polar;  // kind polar, or final_approach polar
  FinalApproach final_approach = FinalApproach::kNone;
  HandoverParams handover;      // final_approach polar

  // Throws InvalidInput (fields under velocity_controller) for invalid parameters and for
  // final_approach polar with a reference that never rests. With kind polar, final_approach
  // and handover are not used.
  void validate(const Reference& ref) const;
  // The controller for this reference (the hand-over starts from its rest time).
  VelocityController build(const Reference& ref) const;
};

// dynamic: the full loop, velocities driven by torques (TPTC).
// kinematic: velocities equal x2* + v_d exactly (TPVC); no torque layer.
enum class PlantMode { kDynamic, kKinematic };
const char* to_string(PlantMode m);

// dopri5: Dormand-Prince 5(4) (odeint); dop853: Dormand-Prince 8(5,3) (dop853.hpp); rk4: fixed
// step. integrator.hpp states the error control of each. auto picks one of the two adaptive
// methods from the reference (resolved_integrator below).
enum class IntegratorKind { kDopri5, kRk4, kDop853, kAuto };
const char* to_string(IntegratorKind k);  // dopri5, rk4, dop853, auto
inline bool is_adaptive(IntegratorKind k) { return k != IntegratorKind::kRk4; }

// The default, auto at rtol = atol = 1e-8, was chosen by measurement (docs/performance.md,
// bench/work_precision.cpp). On the paper's references dop853 agrees with 1e-10 to better than
// 1e-6 with 35 to 55 % of dopri5's right-hand-side evaluations, and on a samples spline (the
// figure-eight at 20 Hz) it is 1e-8 from its converged value. On a path timed by a speed
// profile it is not: waypoints_loop's M_hat is 3.7e-6 from its converged value at 1e-8 and
// 2.1e-7 at 1e-10, while dopri5 is within 1e-7 at 1e-8 (Reference::has_speed_profile).
struct IntegratorOptions {
  IntegratorKind kind = IntegratorKind::kAuto;
  double rtol = 1e-8;            // relative tolerance (adaptive methods)
  double atol = 1e-8;            // absolute tolerance (adaptive methods)
  double step_s = 1e-3;          // RK4 fixed step
  long max_steps = 20'000'000;   // accepted-step budget
};

// o with auto replaced: dopri5 for the continuous loop on a reference with a speed profile
// (Reference::has_speed_profile), dop853 otherwise (also for the sampled-data plant, whose ODE
// between samples does not contain the reference). Any other method is returned as it is.
IntegratorOptions resolved_integrator(const IntegratorOptions& o, bool profiled_reference);

// Which plant the controller drives.
//   ideal:  the reduced model (6) integrated as an ODE (the paper's setting);
//   mujoco: a MuJoCo 2.2 model (MJCF) with wheels, contacts and casters; always sampled-data.
enum class PlantKind { kIdeal, kMujoco };
const char* to_string(PlantKind k);

struct PlantSpec {
  PlantKind kind = PlantKind::kIdeal;
  std::string model = "shipped";  // MJCF path, or "shipped" for models/diffdrive.xml
  std::string chassis_body = "chassis";
  std::string right_actuator = "right_motor";
  std::string left_actuator = "left_motor";
};

// rate_hz = 0: continuous control, as in the paper. Otherwise a sampled-data loop at rate_hz
// (10 Hz to 10 kHz): sample the sensors (sensing.hpp), compute tau_bar, hold it for one period
// (zero-order hold), and advance the estimates over the period.
// latency_s in [0, 1]: the command computed from the sample at t_k is applied from t_k +
// latency_s (exactly, also when it is not a whole number of periods) until the next command
// takes over; zero wheel torque is applied before the first command arrives.
// estimator_update: how the estimates advance over a hold interval h, with the controller's
// outputs held:
//   euler       forward Euler of (19), (20): the internal model's undamped oscillator grows
//               by |1 + j omega h| per period (at 100 Hz: 0.045 /s), which can make the loop
//               diverge in long runs (docs/robustness.md);
//   exact_hold  (19) as Euler (exact: its rate is held), (20) exactly for its held forcing:
//               tau_m_hat+ = e^{E h} tau_m_hat + int_0^h e^{E s} ds P^{-1} F^T e.
// plant_integrator: how the ideal plant's reduced model (6) is advanced over a held period
// (every actuator key at its default, no encoders; lag, wheel friction and MuJoCo are not
// affected):
//   auto        one step of the 4-stage Gauss-Legendre collocation method (order 8), solved
//               exactly (sampled_plants.hpp, HeldGaussLegendre), on every period where its a
//               priori local-error estimate is below 1e-3 min(integrator.rtol, atol); the
//               integrator: section's method on the others (and on all with method rk4);
//   integrator  the integrator: section's method on every period (dop853 by default; the
//               only behaviour before issue 32).
enum class PlantIntegrator { kAuto, kIntegrator };
const char* to_string(PlantIntegrator p);  // auto, integrator

struct ControlOptions {
  double rate_hz = 0.0;
  double latency_s = 0.0;
  // exact_hold by default (issue 30): forward Euler of the internal model diverged at 100 Hz
  // within 400 s on the circle (test_long_run); euler below 1 kHz is warned (euler_estimator)
  EstimatorUpdate estimator_update = EstimatorUpdate::kExactHold;
  // auto by default (issue 32): the held period at the cost of 4 right-hand sides
  PlantIntegrator plant_integrator = PlantIntegrator::kAuto;
};

// Symmetric limit on each wheel torque, |tau_r|, |tau_l| <= limit [N m] (+inf = none). When a
// wheel saturates, both are clamped and, with freeze_adaptation_when_saturated, the estimator
// rates (19), (20) are set to zero for that instant/sample so the estimates do not wind up on
// an error the controller cannot act on. The MuJoCo model's own actuator limits also apply.
struct ActuatorLimits {
  double wheel_torque_n_m = std::numeric_limits<double>::infinity();
  bool freeze_adaptation_when_saturated = true;
};

// When a run counts as converged (summary.json `outcome`, docs/scenarios.md `goal:`).
// The judgement window is the last window_s of the run, [T - window_s, T]; when the reference
// comes to rest inside that window (t_rest > T - window_s), it starts at t_rest instead, so
// that only the rest pose is judged. The run converged when, at every output-grid point of
// the window, the position error sqrt(x_e^2 + y_e^2) <= position_tolerance_m [m] and the
// wrapped heading error |theta_e| <= heading_tolerance_rad [rad].
// Warnings (summary.json `warnings`) use the other fields:
//   saturated           saturated_fraction > max_saturated_fraction;
//   tipped              MuJoCo chassis |roll| or |pitch| > max_tilt_rad;
//   implausible_torque  peak wheel torque > 10 x the actuator limit, or, when unlimited,
//                       > plausible_wheel_torque_n_m (0 = auto: 100 M g r / 2, the torque
//                       per wheel that would accelerate the robot at 100 g; 490 N m for the
//                       paper's 10 kg robot on 0.1 m wheels);
//   estimate_negative   M_hat or I_hat < 0 at any output-grid point;
//   estimate_drift      a run of at least kMinDriftRun_s = 120 s whose M_hat or I_hat moves,
//                       over its last W = min(drift_window_s, t_end / 2) (least-squares
//                       slope), faster than max_estimate_drift_per_h times the plant's
//                       effective M or I per hour (a 10-minute run is judged over its last
//                       5 minutes; a run shorter than 2 minutes is not judged);
//   euler_estimator     control.estimator_update: euler below 1 kHz (adaptive controller);
//   left_corridor       the true position was farther than corridor_m [m] from the planned
//                       path while the reference moved (Summary::corridor_max_path_distance_m);
//   swing               the heading turned more than max_swing_rad [rad] away from the goal
//                       heading after the reference stopped (swing_max_heading_excursion_rad).
// corridor_m and max_swing_rad are NaN by default (off: not judged; YAML `off`); they are
// judged only on a reference that stops.
struct GoalSpec {
  static constexpr double kMinDriftRun_s = 120.0;  // shorter runs are not judged for drift
  double drift_window_s = 600.0;
  double max_estimate_drift_per_h = 0.05;
  double position_tolerance_m = 0.05;
  double heading_tolerance_rad = 0.05;
  double window_s = 5.0;
  double max_saturated_fraction = 0.1;
  double max_tilt_rad = 0.5;
  double plausible_wheel_torque_n_m = 0.0;  // 0 = auto
  double corridor_m = std::numeric_limits<double>::quiet_NaN();     // NaN = off
  double max_swing_rad = std::numeric_limits<double>::quiet_NaN();  // NaN = off

  // The bound implausible_torque uses when the actuators are unlimited [N m].
  double plausible_torque_bound_n_m(double mass_kg, double wheel_radius_m) const;
};

// An obstacle in the world frame [m, rad] (issue 18; checked along the run, collision.hpp):
//   rectangle  {center: [x, y], size: [length, width], yaw_rad}: length along yaw_rad;
//   polygon    {points: [[x, y], ...]}: a simple polygon, convex or not (not self-intersecting).
struct ObstacleSpec {
  bool rectangle = true;
  double center_x_m = 0.0, center_y_m = 0.0, length_m = 0.0, width_m = 0.0, yaw_rad = 0.0;
  Polygon2 points;  // polygon
  Polygon2 polygon() const;
};

struct InitialState {
  double x_m = 0.0, y_m = 0.0, theta_rad = 0.0, v_m_per_s = 0.0, w_rad_per_s = 0.0;
};

// The most output-grid points a run may have (duration_s / output_dt_s): the trace and the
// replay read back from its CSV are held in memory: a 7200 s circle (720 000 points) peaks
// at 492 MB, so about 0.7 GB at this limit.
constexpr double kMaxOutputPoints = 1e6;

struct Scenario {
  std::string name = "unnamed";
  RobotParams robot;
  ReferenceSpec reference;
  VelocityControllerSpec velocity_controller;
  AdaptiveTorqueParams torque_controller;
  DisturbanceParams disturbance;
  PlantMode plant_mode = PlantMode::kDynamic;
  VelocityDisturbanceParams kinematic_disturbance;
  InitialState initial_state;
  double duration_s = 30.0;
  // duration_s: auto (YAML): duration_s is resolved to the reference's rest time
  // + kAutoSettleS + goal.window_s (resolve_duration), i.e. the final approach has 18 s after
  // the stop before the judgement window; with window_s = 2 s the run ends 20 s after the stop.
  bool duration_auto = false;
  static constexpr double kAutoSettleS = 18.0;
  IntegratorOptions integrator;
  double output_dt_s = 0.01;  // at most kMaxOutputPoints grid points over duration_s
  ControlOptions control;
  ActuatorLimits actuator_limits;
  PlantSpec plant;
  GoalSpec goal;
  SensingSpec sensing;    // what the controller reads (default: the plant's state)
  // Obstacles (none by default) and robot.footprint: a convex polygon in the robot frame
  // (footprint.hpp), empty = default_footprint(r, R), the outline of what the replay draws.
  // At most kMaxObstacles obstacles and kMaxPolygonPoints points in a polygon (validate_obstacles).
  static constexpr std::size_t kMaxObstacles = 256;
  static constexpr std::size_t kMaxPolygonPoints = 256;
  std::vector<ObstacleSpec> obstacles;
  Polygon2 footprint;
  Polygon2 footprint_polygon() const {
    return footprint.empty() ? default_footprint(robot.wheel_radius_m, robot.half_track_m) : footprint;
  }
  ActuatorSpec actuator;  // what the motors do (default: ideal)

  // true when sensing, actuator and latency are all at their defaults (the loop is exact)
  bool ideal_sensing_and_actuation() const {
    return sensing.is_truth() && actuator.is_ideal() && control.latency_s == 0.0;
  }

  // With duration_auto, sets duration_s from the reference's rest time (see duration_auto);
  // throws InvalidInput (field duration_s) if the reference never stops. Otherwise nothing.
  void resolve_duration();
  // Throws InvalidInput for the first invalid field.
  void validate() const;
  // The obstacles and robot.footprint part of validate().
  void validate_obstacles() const;
  // The reference; a maneuver without `start` starts at the initial_state pose.
  Reference build_reference() const;
  // torque_controller with the robot's geometry and its `auto` settings derived
  // (nhtrack/control/derived_settings.hpp) for the wheel torque limit L [N m] (NaN:
  // actuator_limits.wheel_torque_n_m) and control.rate_hz; InvalidInput naming the key.
  AdaptiveTorqueParams effective_torque_controller(
      double wheel_torque_limit_n_m = std::numeric_limits<double>::quiet_NaN()) const;
};

}  // namespace nhtrack
