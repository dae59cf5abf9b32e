#include "nhtrack/control/estimator.hpp"
#include "nhtrack/sim/scenario.hpp"

#include "nhtrack/sim/collision.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <variant>

#include "nhtrack/core/error.hpp"
#include "nhtrack/reference/samples.hpp"
#include "nhtrack/sim/simulator.hpp"

namespace nhtrack {

const char* to_string(ReferenceKind k) {
  switch (k) {
    case ReferenceKind::kLine:
      return "line";
    case ReferenceKind::kCircle:
      return "circle";
    case ReferenceKind::kGarage:
      return "garage";
    case ReferenceKind::kParallelParking:
      return "parallel_parking";
    case ReferenceKind::kFixedPose:
      return "fixed_pose";
    case ReferenceKind::kPiecewise:
      return "piecewise";
    case ReferenceKind::kExpression:
      return "expression";
    case ReferenceKind::kSamples:
      return "samples";
    case ReferenceKind::kWaypoints:
      return "waypoints";
    case ReferenceKind::kManeuver:
      return "maneuver";
  }
  return "?";
}

const char* to_string(VelocityControllerKind k) {
  switch (k) {
    case VelocityControllerKind::kPaper:
      return "paper";
    case VelocityControllerKind::kKanayama:
      return "kanayama";
    case VelocityControllerKind::kPolar:
      return "polar";
  }
  return "?";
}
const char* to_string(FinalApproach f) { return f == FinalApproach::kNone ? "none" : "polar"; }
const char* to_string(PlantMode m) { return m == PlantMode::kDynamic ? "dynamic" : "kinematic"; }
const char* to_string(PlantKind k) { return k == PlantKind::kIdeal ? "ideal" : "mujoco"; }
const char* to_string(PlantIntegrator p) {
  return p == PlantIntegrator::kAuto ? "auto" : "integrator";
}
const char* to_string(IntegratorKind k) {
  switch (k) {
    case IntegratorKind::kDopri5:
      return "dopri5";
    case IntegratorKind::kRk4:
      return "rk4";
    case IntegratorKind::kDop853:
      return "dop853";
    case IntegratorKind::kAuto:
      return "auto";
  }
  return "?";
}

IntegratorOptions resolved_integrator(const IntegratorOptions& o, bool profiled_reference) {
  IntegratorOptions out = o;
  if (o.kind == IntegratorKind::kAuto)
    out.kind = profiled_reference ? IntegratorKind::kDopri5 : IntegratorKind::kDop853;
  return out;
}

Reference ReferenceSpec::build(const PlanningSpace* space) const {
  switch (kind) {
    case ReferenceKind::kLine:
      return Reference::line(line);
    case ReferenceKind::kCircle:
      return Reference::circle(circle);
    case ReferenceKind::kGarage:
      return Reference::garage();
    case ReferenceKind::kParallelParking:
      return Reference::parallel_parking(parallel.a_m, parallel.b_m, parallel.c_rad_per_s);
    case ReferenceKind::kFixedPose:
      return Reference::fixed_pose(hold);
    case ReferenceKind::kPiecewise:
      return Reference(pieces, "reference");
    case ReferenceKind::kExpression:
      // the compiled curve, unless the fields changed since it was made
      if (expression_curve && expression_curve->spec() == expression)
        return Reference::expression(expression_curve);
      return Reference::expression(ExpressionCurve::compile(
          expression, std::numeric_limits<double>::infinity(), "reference"));
    case ReferenceKind::kSamples:
      if (samples_curve && samples_curve->spec() == samples)
        return Reference::samples(samples_curve);
      if (samples.file.empty())
        throw InvalidInput("reference.file", "(missing)", "is required when type is samples");
      return Reference::samples(SampledCurve::load(samples));
    case ReferenceKind::kWaypoints:
      if (waypoints_path && waypoints_path->spec() == waypoints)
        return Reference::waypoints(waypoints_path);
      return Reference::waypoints(WaypointPath::build(waypoints, "reference"));
    case ReferenceKind::kManeuver:
      if (!maneuver.start)
        throw InvalidInput("reference.start", "(missing)",
                           "is required to build a maneuver without a scenario (which starts it "
                           "at initial_state)");
      return Reference::maneuver(ManeuverPlan::plan(maneuver, *maneuver.start, "reference", space));
  }
  return Reference::paper_line();
}

Reference ReferenceSpec::build(const std::array<double, 3>& default_start,
                               const PlanningSpace* space) const {
  if (kind != ReferenceKind::kManeuver || maneuver.start) return build(space);
  return Reference::maneuver(ManeuverPlan::plan(maneuver, default_start, "reference", space));
}

Polygon2 ObstacleSpec::polygon() const {
  if (!rectangle) return points;
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad), a = 0.5 * length_m, b = 0.5 * width_m;
  Polygon2 p;
  for (const auto& [u, v] : {std::pair{-a, -b}, std::pair{a, -b}, std::pair{a, b}, std::pair{-a, b}})
    p.push_back({center_x_m + c * u - s * v, center_y_m + s * u + c * v});
  return p;
}

void Scenario::resolve_duration() {
  if (!duration_auto) return;
  const double rest = build_reference().rest_time_s();
  if (!std::isfinite(rest))
    throw InvalidInput("duration_s", "auto",
                       "needs a reference that comes to rest (this " +
                           std::string(to_string(reference.kind)) +
                           " reference never stops); give the duration in seconds");
  duration_s = rest + kAutoSettleS + goal.window_s;
}

Reference Scenario::build_reference() const {
  // an expression's heading table reaches the end of the run (duration_s is checked later)
  // a maneuver plans around the obstacles (none: the exact path)
  PlanningSpace space;
  if (!obstacles.empty()) {
    validate_obstacles();  // before the planner sees them
    space.footprint = footprint_polygon();
    for (const ObstacleSpec& o : obstacles) space.obstacles.push_back(o.polygon());
  }
  const Reference r = reference.build({initial_state.x_m, initial_state.y_m, initial_state.theta_rad},
                                      space.obstacles.empty() ? nullptr : &space);
  return std::isfinite(duration_s) && duration_s > 0.0 ? r.covering(duration_s) : r;
}

void VelocityControllerSpec::validate(const Reference& ref) const {
  const std::string f = "velocity_controller";
  if (kind == VelocityControllerKind::kPaper) paper.validate(f.c_str());
  else if (kind == VelocityControllerKind::kKanayama) kanayama.validate(f.c_str());
  if (kind == VelocityControllerKind::kPolar) {
    // final_approach and handover are not used: the polar law is already the parking law
    polar.validate(f + ".polar");
    return;
  }
  if (final_approach == FinalApproach::kNone) return;
  if (!std::isfinite(ref.rest_time_s()))
    throw InvalidInput(f + ".final_approach", to_string(final_approach),
                       "the reference never comes to rest (no final hold), so there is no final "
                       "approach to hand over to");
  polar.validate(f + ".polar");
  handover.validate(f + ".handover");
}

VelocityController VelocityControllerSpec::build(const Reference& ref) const {
  validate(ref);
  if (kind == VelocityControllerKind::kPolar) return PolarVelocityController(polar);
  PrimaryVelocityController primary =
      kind == VelocityControllerKind::kPaper
          ? PrimaryVelocityController(PaperVelocityController(paper))
          : PrimaryVelocityController(KanayamaVelocityController(kanayama));
  if (final_approach == FinalApproach::kNone)
    return std::visit([](const auto& k) { return VelocityController(k); }, primary);
  return HandoverVelocityController(primary, PolarVelocityController(polar), ref.rest_time_s(),
                                    handover);
}


double GoalSpec::plausible_torque_bound_n_m(double mass_kg, double wheel_radius_m) const {
  if (plausible_wheel_torque_n_m > 0.0) return plausible_wheel_torque_n_m;
  constexpr double kG = 9.80665;  // m/s^2
  return 100.0 * mass_kg * kG * wheel_radius_m / 2.0;
}

namespace {
void positive(const char* field, double v) {
  if (!std::isfinite(v) || v <= 0.0) throw InvalidInput(field, format_number(v), "must be finite and > 0");
}
void finite(const char* field, double v) {
  if (!std::isfinite(v)) throw InvalidInput(field, format_number(v), "must be finite");
}
}  // namespace

namespace {
// the thinnest obstacle accepted [m]: planned motions are checked at poses spaced by half the
// thinnest obstacle's width (obstacle_planner.hpp), so a thinner one means unbounded work
// (a 1e-300 m kerb never finished planning; tests/property_test.sh seed 4)
constexpr double kMinObstacleWidth_m = 1e-3;
constexpr const char* kThinWhy =
    " (planned motions are checked at half the thinnest obstacle's width)";
}  // namespace

void Scenario::validate_obstacles() const {
  // sizes first: the polygon checks are quadratic in the points, and every planned and
  // simulated pose is checked against every obstacle
  if (obstacles.size() > kMaxObstacles)
    throw InvalidInput("obstacles", std::to_string(obstacles.size()) + " obstacles",
                       "at most " + std::to_string(kMaxObstacles) + " are supported");
  for (std::size_t i = 0; i < obstacles.size(); ++i)
    if (!obstacles[i].rectangle && obstacles[i].points.size() > kMaxPolygonPoints)
      throw InvalidInput("obstacles[" + std::to_string(i) + "].points",
                         std::to_string(obstacles[i].points.size()) + " points",
                         "at most " + std::to_string(kMaxPolygonPoints) + " are supported");
  if (footprint.size() > kMaxPolygonPoints)
    throw InvalidInput("robot.footprint", std::to_string(footprint.size()) + " points",
                       "at most " + std::to_string(kMaxPolygonPoints) + " are supported");
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const ObstacleSpec& o = obstacles[i];
    const std::string f = "obstacles[" + std::to_string(i) + "]";
    if (o.rectangle) {
      for (double v : {o.center_x_m, o.center_y_m, o.yaw_rad})
        if (!std::isfinite(v)) throw InvalidInput(f, format_number(v), "must be finite");
      if (!(std::isfinite(o.length_m) && o.length_m > 0 && std::isfinite(o.width_m) && o.width_m > 0))
        throw InvalidInput(f + ".size", "[" + format_number(o.length_m) + ", " + format_number(o.width_m) + "]",
                           "length and width must be finite and > 0");
      if (std::min(o.length_m, o.width_m) < kMinObstacleWidth_m)
        throw InvalidInput(f + ".size", "[" + format_number(o.length_m) + ", " + format_number(o.width_m) + "]",
                           "length and width must be >= " + format_number(kMinObstacleWidth_m) + " m" +
                               kThinWhy);
    } else if (const std::string e = simple_polygon_error(o.points); !e.empty()) {
      throw InvalidInput(f + ".points", std::to_string(o.points.size()) + " points", e);
    } else if (const double w = polygon_width_m(o.points); w < kMinObstacleWidth_m) {
      throw InvalidInput(f + ".points", std::to_string(o.points.size()) + " points",
                         "its width (between the closest two parallel lines enclosing it) is " +
                             format_number(w) + " m; it must be >= " +
                             format_number(kMinObstacleWidth_m) + " m" + kThinWhy);
    }
  }
  if (!footprint.empty()) {
    if (const std::string e = simple_polygon_error(footprint); !e.empty())
      throw InvalidInput("robot.footprint", std::to_string(footprint.size()) + " points", e);
    if (!is_convex(footprint))
      throw InvalidInput("robot.footprint", std::to_string(footprint.size()) + " points",
                         "must be convex (the swept check covers each step by a convex hull)");
  }
}

AdaptiveTorqueParams Scenario::effective_torque_controller(double limit) const {
  AdaptiveTorqueParams p;
  torque_controller.with_geometry(robot.wheel_radius_m, robot.half_track_m)
      .with_derived(std::isnan(limit) ? actuator_limits.wheel_torque_n_m : limit, control.rate_hz, p);
  return p;
}

void Scenario::validate() const {
  robot.validate("robot");
  velocity_controller.validate(build_reference());
  const AdaptiveTorqueParams torque = effective_torque_controller();
  torque.validate("torque_controller");
  disturbance.validate("disturbance");
  kinematic_disturbance.validate("kinematic_disturbance");
  finite("initial_state.x_m", initial_state.x_m);
  finite("initial_state.y_m", initial_state.y_m);
  finite("initial_state.theta_rad", initial_state.theta_rad);
  finite("initial_state.v_m_per_s", initial_state.v_m_per_s);
  finite("initial_state.w_rad_per_s", initial_state.w_rad_per_s);
  positive("duration_s", duration_s);
  positive("output_dt_s", output_dt_s);
  // a samples reference ending in motion: where its hold begins, v_r would step to 0
  if (reference.kind == ReferenceKind::kSamples && reference.samples_curve &&
      reference.samples_curve->spec() == reference.samples &&
      duration_s > reference.samples_curve->duration_s()) {
    const SampledCurve& c = *reference.samples_curve;
    const std::size_t last = c.num_parts() - 1;
    const double v_end = c.sample(last, c.part_duration_s(last)).v;
    // the last row is on line rows + 1 (after the header; no blank line between rows)
    const int line = static_cast<int>(c.fit_report().rows) + 1;
    if (std::abs(v_end) > c.spec().max_speed_mismatch_m_per_s)
      throw InvalidInput("t_s", format_number(c.duration_s()),
                         "the samples end at " + [&] {
                           char b[32];
                           std::snprintf(b, sizeof b, "%.4g", v_end);
                           return std::string(b);
                         }() +
                             " m/s and the run lasts past them (duration_s = " +
                             format_number(duration_s) +
                             " s): the hold that follows would step v_r to 0; end the samples "
                             "at rest (v_m_per_s = 0 on the last row) or end the run at " +
                             format_number(c.duration_s()) + " s",
                         SourceLocation{c.spec().file, line, 1});
  }
  // the trace is held in memory: 1e6 rows are about 0.7 GB with the replay, within the 1 GB
  // that any input may take (docs/scenarios.md, Limits)
  if (duration_s / output_dt_s > kMaxOutputPoints)
    throw InvalidInput("output_dt_s", format_number(output_dt_s),
                       "gives " + format_number(std::floor(duration_s / output_dt_s)) +
                           " output points over duration_s = " + format_number(duration_s) +
                           " s; at most 1e6 are allowed (output_dt_s >= " +
                           format_number(duration_s / kMaxOutputPoints) + " s for this duration)");
  if (control.rate_hz > 0.0 && duration_s * control.rate_hz > 1e10)
    throw InvalidInput("duration_s", format_number(duration_s),
                       "needs more than 1e10 control samples at " + format_number(control.rate_hz) +
                           " Hz");
  if (is_adaptive(integrator.kind)) {
    positive("integrator.rtol", integrator.rtol);
    positive("integrator.atol", integrator.atol);
  } else {
    positive("integrator.step_s", integrator.step_s);
  }
  const double rate = control.rate_hz;
  if (!(rate == 0.0 || (std::isfinite(rate) && rate >= 10.0 && rate <= 10000.0)))
    throw InvalidInput("control.rate_hz", format_number(rate),
                       "must be continuous or between 10 and 10000 Hz");
  const double lim = actuator_limits.wheel_torque_n_m;
  if (std::isnan(lim) || lim <= 0.0)
    throw InvalidInput("actuator_limits.wheel_torque_n_m", format_number(lim),
                       "must be > 0 (or unlimited)");
  if (plant.kind == PlantKind::kMujoco) {
    if (rate == 0.0)
      throw InvalidInput("control.rate_hz", "continuous",
                         "plant.type mujoco runs a sampled-data loop: set control.rate_hz "
                         "(10 to 10000 Hz)");
    if (plant_mode == PlantMode::kKinematic)
      throw InvalidInput("plant_mode", "kinematic", "the mujoco plant needs plant_mode dynamic");
    (void)resolve_model_path(plant);  // the MJCF file must exist before any work starts
  }
  if (!(std::isfinite(control.latency_s) && control.latency_s >= 0.0 && control.latency_s <= 1.0))
    throw InvalidInput("control.latency_s", format_number(control.latency_s),
                       "must be between 0 and 1 s");
  sensing.validate(rate);
  actuator.validate();
  if (rate == 0.0 && torque.robust.regressor_velocity_time_constant_s > 0.0)
    throw InvalidInput("torque_controller.robust.regressor_velocity_time_constant_s",
                       format_number(torque_controller.robust.regressor_velocity_time_constant_s),
                       "needs the sampled-data loop: set control.rate_hz (10 to 10000 Hz)");
  if (torque_controller.estimator.type != EstimatorType::kGradient) {
    if (rate == 0.0)
      throw InvalidInput("torque_controller.estimator.type", to_string(torque_controller.estimator.type),
                         "needs the sampled-data loop: set control.rate_hz (10 to 10000 Hz)");
    ResolvedEstimator est;
    resolve_estimator(torque, rate, actuator_limits.wheel_torque_n_m, est);
  }
  if (rate == 0.0 && !ideal_sensing_and_actuation()) {
    // name the key that asked for the sampled-data loop
    std::string field, value;
    auto pick = [&](const char* f, double v) {
      if (field.empty() && v != 0.0) field = f, value = format_number(v);
    };
    pick("control.latency_s", control.latency_s);
    pick("actuator.time_constant_s", actuator.time_constant_s);
    pick("actuator.coulomb_friction_n_m", actuator.coulomb_friction_n_m);
    pick("actuator.viscous_friction_n_m_s", actuator.viscous_friction_n_m_s);
    pick("actuator.torque_resolution_n_m", actuator.torque_resolution_n_m);
    if (field.empty() && sensing.pose != PoseSource::kTruth)
      field = "sensing.pose", value = to_string(sensing.pose);
    if (field.empty() && sensing.velocity != VelocitySource::kTruth)
      field = "sensing.velocity", value = to_string(sensing.velocity);
    pick("sensing.noise.position_sd_m", sensing.noise.position_sd_m);
    pick("sensing.noise.heading_sd_rad", sensing.noise.heading_sd_rad);
    pick("sensing.noise.velocity_relative_sd", sensing.noise.velocity_relative_sd);
    pick("sensing.noise.velocity_sd_m_per_s", sensing.noise.velocity_sd_m_per_s);
    pick("sensing.noise.angular_velocity_sd_rad_per_s", sensing.noise.angular_velocity_sd_rad_per_s);
    throw InvalidInput(field, value,
                       "needs the sampled-data loop: set control.rate_hz (10 to 10000 Hz)");
  }
  if (plant_mode == PlantMode::kKinematic && rate > 0.0)
    throw InvalidInput("control.rate_hz", format_number(rate),
                       "sampled-data control needs plant_mode dynamic");
  positive("goal.position_tolerance_m", goal.position_tolerance_m);
  positive("goal.heading_tolerance_rad", goal.heading_tolerance_rad);
  positive("goal.window_s", goal.window_s);
  if (!(goal.max_saturated_fraction >= 0.0 && goal.max_saturated_fraction <= 1.0))
    throw InvalidInput("goal.max_saturated_fraction", format_number(goal.max_saturated_fraction),
                       "must be between 0 and 1");
  positive("goal.max_tilt_rad", goal.max_tilt_rad);
  positive("goal.drift_window_s", goal.drift_window_s);
  positive("goal.max_estimate_drift_per_h", goal.max_estimate_drift_per_h);
  validate_obstacles();
  for (const auto& [f, v] : {std::pair{"goal.corridor_m", goal.corridor_m},
                             std::pair{"goal.max_swing_rad", goal.max_swing_rad}})
    if (!std::isnan(v) && !(std::isfinite(v) && v > 0.0))
      throw InvalidInput(f, format_number(v), "must be > 0 (or off)");
  if (!(std::isfinite(goal.plausible_wheel_torque_n_m) && goal.plausible_wheel_torque_n_m >= 0.0))
    throw InvalidInput("goal.plausible_wheel_torque_n_m",
                       format_number(goal.plausible_wheel_torque_n_m), "must be > 0 (or auto)");
  if (integrator.max_steps <= 0)
    throw InvalidInput("integrator.max_steps", std::to_string(integrator.max_steps), "must be > 0");
}

}  // namespace nhtrack
