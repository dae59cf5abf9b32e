// The `sensing:` and `actuator:` sections, read and emitted. `show` emits them only when some
// key differs from its default, so that the scenarios of the paper print as before.
#include "yaml_reader.hpp"

namespace nhtrack::detail {
namespace {

void read_encoders(Reader& r, const YAML::Node& n, const std::string& f, EncoderSpec& e) {
  r.map(n, f, {"counts_per_rev", "velocity_filter_time_constant_s"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "counts_per_rev") e.counts_per_rev = r.integer(v, path);
          else e.velocity_filter_time_constant_s = r.number(v, path);
        });
}

void read_odometry(Reader& r, const YAML::Node& n, const std::string& f, OdometrySpec& o) {
  r.map(n, f,
        {"wheel_radius_error", "right_wheel_radius_error", "left_wheel_radius_error",
         "half_track_error"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          const double x = r.number(v, path);
          if (k == "wheel_radius_error") o.wheel_radius_error = x;
          else if (k == "right_wheel_radius_error") o.right_wheel_radius_error = x;
          else if (k == "left_wheel_radius_error") o.left_wheel_radius_error = x;
          else o.half_track_error = x;
        });
}

void read_localization(Reader& r, const YAML::Node& n, const std::string& f, LocalizationSpec& l) {
  r.map(n, f, {"rate_hz", "position_sd_m", "heading_sd_rad", "latency_s"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          const double x = r.number(v, path);
          if (k == "rate_hz") l.rate_hz = x;
          else if (k == "position_sd_m") l.position_sd_m = x;
          else if (k == "heading_sd_rad") l.heading_sd_rad = x;
          else l.latency_s = x;
        });
}

void read_noise(Reader& r, const YAML::Node& n, const std::string& f, NoiseSpec& s) {
  r.map(n, f,
        {"position_sd_m", "heading_sd_rad", "velocity_relative_sd", "velocity_sd_m_per_s",
         "angular_velocity_sd_rad_per_s"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          const double x = r.number(v, path);
          if (k == "position_sd_m") s.position_sd_m = x;
          else if (k == "heading_sd_rad") s.heading_sd_rad = x;
          else if (k == "velocity_relative_sd") s.velocity_relative_sd = x;
          else if (k == "velocity_sd_m_per_s") s.velocity_sd_m_per_s = x;
          else s.angular_velocity_sd_rad_per_s = x;
        });
}

}  // namespace

void read_sensing(Reader& r, const YAML::Node& n, const std::string& f, SensingSpec& s) {
  r.map(n, f, {"seed", "pose", "velocity", "encoders", "odometry", "localization", "noise", "fused"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "seed") {
            const long x = r.integer(v, path);
            if (x < 0) r.fail(v, path, node_text(v), "must be an integer >= 0");
            s.seed = static_cast<std::uint64_t>(x);
          } else if (k == "pose") {
            const std::string p = r.choice(v, path, {"truth", "odometry", "localization", "fused"});
            s.pose = p == "truth"        ? PoseSource::kTruth
                     : p == "odometry"   ? PoseSource::kOdometry
                     : p == "localization" ? PoseSource::kLocalization
                                         : PoseSource::kFused;
          } else if (k == "velocity") {
            s.velocity = r.choice(v, path, {"truth", "encoders"}) == "truth"
                             ? VelocitySource::kTruth
                             : VelocitySource::kEncoders;
          } else if (k == "encoders") {
            read_encoders(r, v, path, s.encoders);
          } else if (k == "odometry") {
            read_odometry(r, v, path, s.odometry);
          } else if (k == "localization") {
            read_localization(r, v, path, s.localization);
          } else if (k == "noise") {
            read_noise(r, v, path, s.noise);
          } else {
            r.map(v, path, {"wheel_increment_relative_sd"},
                  [&](const std::string&, const YAML::Node& x, const std::string& p2) {
                    s.fused.wheel_increment_relative_sd = r.number(x, p2);
                  });
          }
        });
}

void read_actuator(Reader& r, const YAML::Node& n, const std::string& f, ActuatorSpec& a) {
  r.map(n, f,
        {"time_constant_s", "coulomb_friction_n_m", "viscous_friction_n_m_s",
         "torque_resolution_n_m", "friction_step_s", "friction_solver"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "friction_solver") {
            a.friction_solver = r.choice(v, path, {"events", "time_stepping"}) == "events"
                                    ? ActuatorSpec::FrictionSolver::kEvents
                                    : ActuatorSpec::FrictionSolver::kTimeStepping;
            return;
          }
          const double x = r.number(v, path);
          if (k == "time_constant_s") a.time_constant_s = x;
          else if (k == "coulomb_friction_n_m") a.coulomb_friction_n_m = x;
          else if (k == "viscous_friction_n_m_s") a.viscous_friction_n_m_s = x;
          else if (k == "torque_resolution_n_m") a.torque_resolution_n_m = x;
          else a.friction_step_s = x;
        });
}

void emit_sensing(YAML::Emitter& em, const SensingSpec& s) {
  const SensingSpec d;
  const bool defaults = s.is_truth() && s.seed == 0 && !s.uses_encoders() &&
                        s.encoders.counts_per_rev == 0 &&
                        s.encoders.velocity_filter_time_constant_s == 0.0 &&
                        s.localization.rate_hz == 0.0 && s.odometry.wheel_radius_error == 0.0 &&
                        s.odometry.right_wheel_radius_error == 0.0 &&
                        s.odometry.left_wheel_radius_error == 0.0 &&
                        s.odometry.half_track_error == 0.0 &&
                        s.fused.wheel_increment_relative_sd == d.fused.wheel_increment_relative_sd;
  if (defaults) return;
  em << YAML::Key << "sensing" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "seed" << YAML::Value << s.seed;
  em << YAML::Key << "pose" << YAML::Value << to_string(s.pose);
  em << YAML::Key << "velocity" << YAML::Value << to_string(s.velocity);
  em << YAML::Key << "encoders" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "counts_per_rev" << YAML::Value << s.encoders.counts_per_rev;
  emit_num(em, "velocity_filter_time_constant_s", s.encoders.velocity_filter_time_constant_s);
  em << YAML::EndMap;
  em << YAML::Key << "odometry" << YAML::Value << YAML::BeginMap;
  emit_num(em, "wheel_radius_error", s.odometry.wheel_radius_error);
  emit_num(em, "right_wheel_radius_error", s.odometry.right_wheel_radius_error);
  emit_num(em, "left_wheel_radius_error", s.odometry.left_wheel_radius_error);
  emit_num(em, "half_track_error", s.odometry.half_track_error);
  em << YAML::EndMap;
  em << YAML::Key << "localization" << YAML::Value << YAML::BeginMap;
  emit_num(em, "rate_hz", s.localization.rate_hz);
  emit_num(em, "position_sd_m", s.localization.position_sd_m);
  emit_num(em, "heading_sd_rad", s.localization.heading_sd_rad);
  emit_num(em, "latency_s", s.localization.latency_s);
  em << YAML::EndMap;
  em << YAML::Key << "noise" << YAML::Value << YAML::BeginMap;
  emit_num(em, "position_sd_m", s.noise.position_sd_m);
  emit_num(em, "heading_sd_rad", s.noise.heading_sd_rad);
  emit_num(em, "velocity_relative_sd", s.noise.velocity_relative_sd);
  emit_num(em, "velocity_sd_m_per_s", s.noise.velocity_sd_m_per_s);
  emit_num(em, "angular_velocity_sd_rad_per_s", s.noise.angular_velocity_sd_rad_per_s);
  em << YAML::EndMap;
  em << YAML::Key << "fused" << YAML::Value << YAML::BeginMap;
  emit_num(em, "wheel_increment_relative_sd", s.fused.wheel_increment_relative_sd);
  em << YAML::EndMap;
  em << YAML::EndMap;
}

void emit_actuator(YAML::Emitter& em, const ActuatorSpec& a) {
  if (a.is_ideal() && a.friction_step_s == ActuatorSpec{}.friction_step_s &&
      a.friction_solver == ActuatorSpec{}.friction_solver)
    return;
  em << YAML::Key << "actuator" << YAML::Value << YAML::BeginMap;
  emit_num(em, "time_constant_s", a.time_constant_s);
  emit_num(em, "coulomb_friction_n_m", a.coulomb_friction_n_m);
  emit_num(em, "viscous_friction_n_m_s", a.viscous_friction_n_m_s);
  emit_num(em, "torque_resolution_n_m", a.torque_resolution_n_m);
  em << YAML::Key << "friction_solver" << YAML::Value << to_string(a.friction_solver);
  emit_num(em, "friction_step_s", a.friction_step_s);
  em << YAML::EndMap;
}

}  // namespace nhtrack::detail
