// scenario_to_yaml: the effective scenario as a YAML file that loads back to the same scenario.
#include <cmath>

#include "yaml_reader.hpp"

namespace nhtrack {
using namespace detail;

namespace {

}  // namespace

std::string scenario_to_yaml(const Scenario& sc) {
  YAML::Emitter em;
  em << YAML::BeginMap;
  em << YAML::Key << "name" << YAML::Value << sc.name;
  em << YAML::Key << "plant_mode" << YAML::Value << to_string(sc.plant_mode);
  if (sc.duration_auto) em << YAML::Key << "duration_s" << YAML::Value << "auto";
  else emit_num(em, "duration_s", sc.duration_s);
  emit_num(em, "output_dt_s", sc.output_dt_s);

  em << YAML::Key << "robot" << YAML::Value << YAML::BeginMap;
  emit_num(em, "mass_kg", sc.robot.mass_kg);
  emit_num(em, "yaw_inertia_kg_m2", sc.robot.yaw_inertia_kg_m2);
  emit_num(em, "wheel_radius_m", sc.robot.wheel_radius_m);
  emit_num(em, "half_track_m", sc.robot.half_track_m);
  emit_num(em, "friction_v_n_s_per_m", sc.robot.friction_v_n_s_per_m);
  emit_num(em, "friction_w_n_m_s", sc.robot.friction_w_n_m_s);
  emit_num(em, "com_offset_m", sc.robot.com_offset_m);
  auto emit_points = [&](const Polygon2& pts) {
    em << YAML::Flow << YAML::BeginSeq;
    for (const Point2& q : pts) em << YAML::Flow << YAML::BeginSeq << format_number(q[0]) << format_number(q[1]) << YAML::EndSeq;
    em << YAML::EndSeq;
  };
  if (!sc.footprint.empty()) {
    em << YAML::Key << "footprint" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "points" << YAML::Value;
    emit_points(sc.footprint);
    em << YAML::EndMap;
  }
  em << YAML::EndMap;
  if (!sc.obstacles.empty()) {
    em << YAML::Key << "obstacles" << YAML::Value << YAML::BeginSeq;
    for (const ObstacleSpec& o : sc.obstacles) {
      em << YAML::Flow << YAML::BeginMap;
      if (o.rectangle) {
        em << YAML::Key << "center" << YAML::Value;
        em << YAML::Flow << YAML::BeginSeq << format_number(o.center_x_m) << format_number(o.center_y_m) << YAML::EndSeq;
        em << YAML::Key << "size" << YAML::Value;
        em << YAML::Flow << YAML::BeginSeq << format_number(o.length_m) << format_number(o.width_m) << YAML::EndSeq;
        em << YAML::Key << "yaw_rad" << YAML::Value << format_number(o.yaw_rad);
      } else {
        em << YAML::Key << "points" << YAML::Value;
        emit_points(o.points);
      }
      em << YAML::EndMap;
    }
    em << YAML::EndSeq;
  }

  emit_reference(em, sc.reference);

  emit_velocity_controller(em, sc.velocity_controller);
  {
    // the `auto` settings and the estimator's derived defaults, when the scenario gives what
    // they need
    AdaptiveTorqueParams derived;
    bool has_derived = false;
    try {
      derived = sc.effective_torque_controller();
      has_derived = true;
    } catch (const InvalidInput&) {
    }
    ResolvedEstimator est;
    bool resolved = false;
    if (has_derived && sc.torque_controller.estimator.type != EstimatorType::kGradient) {
      try {
        resolve_estimator(derived, sc.control.rate_hz, sc.actuator_limits.wheel_torque_n_m, est);
        resolved = true;
      } catch (const InvalidInput&) {
      }
    }
    emit_torque_controller(em, sc.torque_controller, resolved ? &est : nullptr, has_derived ? &derived : nullptr);
  }

  const DisturbanceParams& d = sc.disturbance;
  em << YAML::Key << "disturbance" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "enabled" << YAML::Value << d.enabled;
  emit_num(em, "amplitude", d.amplitude);
  emit_num(em, "frequency_rad_per_s", d.frequency_rad_per_s);
  emit_num(em, "offset", d.offset);
  emit_num(em, "transient_gain", d.transient_gain);
  em << YAML::EndMap;

  const VelocityDisturbanceParams& kd = sc.kinematic_disturbance;
  em << YAML::Key << "kinematic_disturbance" << YAML::Value << YAML::BeginMap;
  emit_num(em, "amplitude_v_m_per_s", kd.amplitude_v_m_per_s);
  emit_num(em, "amplitude_w_rad_per_s", kd.amplitude_w_rad_per_s);
  emit_num(em, "decay_rate_per_s", kd.decay_rate_per_s);
  em << YAML::EndMap;

  const InitialState& is = sc.initial_state;
  em << YAML::Key << "initial_state" << YAML::Value << YAML::BeginMap;
  emit_num(em, "x_m", is.x_m);
  emit_num(em, "y_m", is.y_m);
  emit_num(em, "theta_rad", is.theta_rad);
  emit_num(em, "v_m_per_s", is.v_m_per_s);
  emit_num(em, "w_rad_per_s", is.w_rad_per_s);
  em << YAML::EndMap;

  const IntegratorOptions& io = sc.integrator;
  em << YAML::Key << "integrator" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "method" << YAML::Value << to_string(io.kind);
  emit_num(em, "rtol", io.rtol);
  emit_num(em, "atol", io.atol);
  emit_num(em, "step_s", io.step_s);
  em << YAML::Key << "max_steps" << YAML::Value << io.max_steps;
  em << YAML::EndMap;

  em << YAML::Key << "control" << YAML::Value << YAML::BeginMap << YAML::Key << "rate_hz"
     << YAML::Value
     << (sc.control.rate_hz > 0.0 ? format_number(sc.control.rate_hz) : std::string("continuous"));
  emit_num(em, "latency_s", sc.control.latency_s);
  em << YAML::Key << "estimator_update" << YAML::Value << to_string(sc.control.estimator_update);
  em << YAML::Key << "plant_integrator" << YAML::Value << to_string(sc.control.plant_integrator);
  em << YAML::EndMap;
  em << YAML::Key << "actuator_limits" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "wheel_torque_n_m" << YAML::Value
     << (std::isfinite(sc.actuator_limits.wheel_torque_n_m)
             ? format_number(sc.actuator_limits.wheel_torque_n_m)
             : std::string("unlimited"));
  em << YAML::Key << "freeze_adaptation_when_saturated" << YAML::Value
     << sc.actuator_limits.freeze_adaptation_when_saturated;
  em << YAML::EndMap;
  em << YAML::Key << "plant" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "type" << YAML::Value << to_string(sc.plant.kind);
  em << YAML::Key << "model" << YAML::Value << sc.plant.model;
  em << YAML::Key << "chassis_body" << YAML::Value << sc.plant.chassis_body;
  em << YAML::Key << "right_actuator" << YAML::Value << sc.plant.right_actuator;
  em << YAML::Key << "left_actuator" << YAML::Value << sc.plant.left_actuator;
  em << YAML::EndMap;
  const GoalSpec& g = sc.goal;
  em << YAML::Key << "goal" << YAML::Value << YAML::BeginMap;
  emit_num(em, "position_tolerance_m", g.position_tolerance_m);
  emit_num(em, "heading_tolerance_rad", g.heading_tolerance_rad);
  emit_num(em, "window_s", g.window_s);
  emit_num(em, "max_saturated_fraction", g.max_saturated_fraction);
  emit_num(em, "max_tilt_rad", g.max_tilt_rad);
  emit_num(em, "drift_window_s", g.drift_window_s);
  emit_num(em, "max_estimate_drift_per_h", g.max_estimate_drift_per_h);
  em << YAML::Key << "plausible_wheel_torque_n_m" << YAML::Value
     << (g.plausible_wheel_torque_n_m > 0 ? format_number(g.plausible_wheel_torque_n_m)
                                          : std::string("auto"));
  // off is written as YAML's null (~), which YAML 1.1 readers (PyYAML) and 1.2 readers read
  // alike; `off` would be read back as false by the first
  for (const auto& [key, val] : {std::pair{"corridor_m", g.corridor_m}, std::pair{"max_swing_rad", g.max_swing_rad}}) {
    em << YAML::Key << key << YAML::Value;
    if (std::isfinite(val)) em << format_number(val);
    else em << YAML::Null;
  }
  em << YAML::EndMap;
  emit_sensing(em, sc.sensing);
  emit_actuator(em, sc.actuator);

  em << YAML::EndMap;
  return std::string(em.c_str()) + "\n";
}

}  // namespace nhtrack
