#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/collision.hpp"
#include "yaml_reader.hpp"


namespace nhtrack {
namespace fs = std::filesystem;

namespace {
using namespace detail;

// --- sections ----------------------------------------------------------------------------
// [x, y] at `path`
Point2 read_point(Reader& r, const YAML::Node& v, const std::string& path) {
  r.note(path, v);
  if (!v.IsSequence() || v.size() != 2) r.fail(v, path, node_text(v), "must be a point [x, y]");
  return {r.number(v[0], path + "[0]"), r.number(v[1], path + "[1]")};
}

// [[x, y], ...]: a simple polygon (simple_polygon_error); convex when `convex`
Polygon2 read_polygon(Reader& r, const YAML::Node& v, const std::string& path, bool convex) {
  r.note(path, v);
  if (!v.IsSequence()) r.fail(v, path, node_text(v), "must be a list of points [[x, y], ...]");
  Polygon2 p;
  for (std::size_t i = 0; i < v.size(); ++i)
    p.push_back(read_point(r, v[i], path + "[" + std::to_string(i) + "]"));
  if (const std::string e = simple_polygon_error(p); !e.empty()) r.fail(v, path, node_text(v), e);
  if (convex && !is_convex(p))
    r.fail(v, path, node_text(v), "must be convex (the swept check covers each step by a convex hull)");
  return p;
}

// robot.footprint: {size: [length, width], center: [x, y]} (a rectangle, centre default the
// axle midpoint), {points: [[x, y], ...]} (convex), or `default`
void read_footprint(Reader& r, const YAML::Node& n, const std::string& f, Polygon2& fp) {
  r.note(f, n);
  if (n.IsScalar() && n.Scalar() == "default") {
    fp.clear();
    return;
  }
  if (!n.IsMap() || (!n["points"] && !n["size"]))
    r.fail(n, f, node_text(n), "must be {size: [length, width], center: [x, y]}, {points: [[x, y], ...]} or default");
  if (n["points"]) {
    r.map(n, f, {"points"}, [&](const std::string&, const YAML::Node& v, const std::string& path) {
      fp = read_polygon(r, v, path, true);
    });
    return;
  }
  Point2 c{0, 0}, s{0, 0};
  r.map(n, f, {"size", "center"}, [&](const std::string& k, const YAML::Node& v, const std::string& path) {
    const Point2 q = read_point(r, v, path);
    if (k == "center") c = q;
    else if (!(q[0] > 0 && q[1] > 0 && std::isfinite(q[0]) && std::isfinite(q[1])))
      r.fail(v, path, node_text(v), "length and width must be finite and > 0");
    else s = q;
  });
  fp = {{c[0] - s[0] / 2, c[1] - s[1] / 2}, {c[0] + s[0] / 2, c[1] - s[1] / 2},
        {c[0] + s[0] / 2, c[1] + s[1] / 2}, {c[0] - s[0] / 2, c[1] + s[1] / 2}};
}

void read_obstacles(Reader& r, const YAML::Node& n, const std::string& f, std::vector<ObstacleSpec>& out) {
  r.note(f, n);
  if (!n.IsSequence())
    r.fail(n, f, node_text(n), "must be a list of {center: [x, y], size: [length, width], yaw_rad} or {points: [[x, y], ...]}");
  out.clear();
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string pf = f + "[" + std::to_string(i) + "]";
    const YAML::Node o = n[i];
    r.note(pf, o);
    if (!o.IsMap())
      r.fail(o, pf, node_text(o), "must be {center: [x, y], size: [length, width], yaw_rad} or {points: [[x, y], ...]}");
    ObstacleSpec ob;
    ob.rectangle = !o["points"];
    if (!ob.rectangle) {
      r.map(o, pf, {"points"}, [&](const std::string&, const YAML::Node& v, const std::string& path) {
        ob.points = read_polygon(r, v, path, false);
      });
    } else {
      r.unknown_keys(o, pf, {"center", "size", "yaw_rad"});
      for (const char* req : {"center", "size"})
        if (!o[req]) r.fail(o, pf + "." + req, "(missing)", "is required for a rectangle (or give points)");
      r.map(o, pf, {"center", "size", "yaw_rad"}, [&](const std::string& k, const YAML::Node& v, const std::string& path) {
        if (k == "yaw_rad") {
          ob.yaw_rad = r.number(v, path);
          return;
        }
        const Point2 q = read_point(r, v, path);
        if (k == "center") {
          ob.center_x_m = q[0];
          ob.center_y_m = q[1];
        } else if (!(q[0] > 0 && q[1] > 0 && std::isfinite(q[0]) && std::isfinite(q[1]))) {
          r.fail(v, path, node_text(v), "length and width must be finite and > 0");
        } else {
          ob.length_m = q[0];
          ob.width_m = q[1];
        }
      });
    }
    out.push_back(ob);
  }
}

void read_robot(Reader& r, const YAML::Node& n, const std::string& f, RobotParams& p, Polygon2& fp) {
  r.map(n, f,
        {"mass_kg", "yaw_inertia_kg_m2", "wheel_radius_m", "half_track_m", "friction_v_n_s_per_m",
         "friction_w_n_m_s", "com_offset_m", "footprint"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "footprint") {
            read_footprint(r, v, path, fp);
            return;
          }
          double x = r.number(v, path);
          if (k == "mass_kg") p.mass_kg = x;
          else if (k == "yaw_inertia_kg_m2") p.yaw_inertia_kg_m2 = x;
          else if (k == "wheel_radius_m") p.wheel_radius_m = x;
          else if (k == "half_track_m") p.half_track_m = x;
          else if (k == "friction_v_n_s_per_m") p.friction_v_n_s_per_m = x;
          else if (k == "com_offset_m") p.com_offset_m = x;
          else p.friction_w_n_m_s = x;
        });
}

void read_disturbance(Reader& r, const YAML::Node& n, const std::string& f, DisturbanceParams& d) {
  r.map(n, f, {"enabled", "amplitude", "frequency_rad_per_s", "offset", "transient_gain"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "enabled") d.enabled = r.boolean(v, path);
          else if (k == "amplitude") d.amplitude = r.number(v, path);
          else if (k == "frequency_rad_per_s") d.frequency_rad_per_s = r.number(v, path);
          else if (k == "offset") d.offset = r.number(v, path);
          else d.transient_gain = r.number(v, path);
        });
}

void read_kinematic_disturbance(Reader& r, const YAML::Node& n, const std::string& f,
                                VelocityDisturbanceParams& d) {
  r.map(n, f, {"amplitude_v_m_per_s", "amplitude_w_rad_per_s", "decay_rate_per_s"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          const double x = r.number(v, path);
          if (k == "amplitude_v_m_per_s") d.amplitude_v_m_per_s = x;
          else if (k == "amplitude_w_rad_per_s") d.amplitude_w_rad_per_s = x;
          else d.decay_rate_per_s = x;
        });
}

void read_initial_state(Reader& r, const YAML::Node& n, const std::string& f, InitialState& s,
                        bool require_all) {
  const std::vector<std::string> keys = {"x_m", "y_m", "theta_rad", "v_m_per_s", "w_rad_per_s"};
  r.unknown_keys(n, f, keys);
  if (require_all && n.IsMap())
    for (const auto& k : keys)
      if (!n[k]) r.fail(n, f + "." + k, "(missing)", "is required");
  r.map(n, f, keys, [&](const std::string& k, const YAML::Node& v, const std::string& path) {
    const double x = r.number(v, path);
    if (k == "x_m") s.x_m = x;
    else if (k == "y_m") s.y_m = x;
    else if (k == "theta_rad") s.theta_rad = x;
    else if (k == "v_m_per_s") s.v_m_per_s = x;
    else s.w_rad_per_s = x;
  });
}

void read_integrator(Reader& r, const YAML::Node& n, const std::string& f, IntegratorOptions& o) {
  r.map(n, f, {"method", "rtol", "atol", "step_s", "max_steps"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "method") {
            const std::string m = r.choice(v, path, {"auto", "dopri5", "dop853", "rk4"});
            o.kind = m == "auto"     ? IntegratorKind::kAuto
                     : m == "dopri5" ? IntegratorKind::kDopri5
                     : m == "dop853" ? IntegratorKind::kDop853
                                     : IntegratorKind::kRk4;
          }
          else if (k == "rtol") o.rtol = r.number(v, path);
          else if (k == "atol") o.atol = r.number(v, path);
          else if (k == "step_s") o.step_s = r.number(v, path);
          else o.max_steps = r.integer(v, path);
        });
}

const std::vector<std::string> kTopKeys = {
    "name",          "plant_mode",         "duration_s",      "output_dt_s",
    "robot",         "reference",          "velocity_controller", "torque_controller",
    "disturbance",   "kinematic_disturbance", "initial_state", "integrator",
    "control",       "actuator_limits",    "plant",           "goal",
    "sensing",       "actuator",           "obstacles"};

void read_control(Reader& r, const YAML::Node& n, const std::string& f, ControlOptions& c) {
  r.map(n, f, {"rate_hz", "latency_s", "estimator_update", "plant_integrator"}, [&](const std::string& k, const YAML::Node& v, const std::string& path) {
    if (k == "plant_integrator") {
      c.plant_integrator = r.choice(v, path, {"auto", "integrator"}) == "auto"
                               ? PlantIntegrator::kAuto
                               : PlantIntegrator::kIntegrator;
    } else if (k == "estimator_update") {
      c.estimator_update = r.choice(v, path, {"euler", "exact_hold"}) == "euler"
                               ? EstimatorUpdate::kEuler
                               : EstimatorUpdate::kExactHold;
    } else if (k == "latency_s") {
      c.latency_s = r.number(v, path);
    } else if (v.IsScalar() && v.Scalar() == "continuous") {
      r.note(path, v);
      c.rate_hz = 0.0;
    } else {
      c.rate_hz = r.number(v, path);
    }
  });
}

void read_limits(Reader& r, const YAML::Node& n, const std::string& f, ActuatorLimits& a) {
  r.map(n, f, {"wheel_torque_n_m", "freeze_adaptation_when_saturated"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "freeze_adaptation_when_saturated") {
            a.freeze_adaptation_when_saturated = r.boolean(v, path);
          } else if (v.IsScalar() && v.Scalar() == "unlimited") {
            r.note(path, v);
            a.wheel_torque_n_m = std::numeric_limits<double>::infinity();
          } else {
            a.wheel_torque_n_m = r.number(v, path);
          }
        });
}

void read_plant(Reader& r, const YAML::Node& n, const std::string& f, PlantSpec& p) {
  r.map(n, f, {"type", "model", "chassis_body", "right_actuator", "left_actuator"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "type")
            p.kind = r.choice(v, path, {"ideal", "mujoco"}) == "ideal" ? PlantKind::kIdeal
                                                                       : PlantKind::kMujoco;
          else if (k == "model") p.model = r.text(v, path);
          else if (k == "chassis_body") p.chassis_body = r.text(v, path);
          else if (k == "right_actuator") p.right_actuator = r.text(v, path);
          else p.left_actuator = r.text(v, path);
        });
}

// `off`, `false` or null (`null`, `~`, or nothing): the check is off
bool means_off(const YAML::Node& v) {
  if (v.IsNull()) return true;
  if (!v.IsScalar()) return false;
  const std::string& s = v.Scalar();
  return s == "off" || s == "Off" || s == "OFF" || s == "false" || s == "False" || s == "FALSE" ||
         s == "null" || s == "Null" || s == "NULL" || s == "~";
}

void read_goal(Reader& r, const YAML::Node& n, const std::string& f, GoalSpec& g) {
  r.map(n, f,
        {"position_tolerance_m", "heading_tolerance_rad", "window_s", "max_saturated_fraction",
         "max_tilt_rad", "plausible_wheel_torque_n_m", "drift_window_s", "max_estimate_drift_per_h",
         "corridor_m", "max_swing_rad"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          // off: `off`, or YAML's false or null (what a YAML 1.1 reader such as PyYAML makes
          // of `off` when it writes the file back)
          if ((k == "corridor_m" || k == "max_swing_rad") && means_off(v)) {
            r.note(path, v);
            (k == "corridor_m" ? g.corridor_m : g.max_swing_rad) =
                std::numeric_limits<double>::quiet_NaN();
            return;
          }
          if (k == "plausible_wheel_torque_n_m" && v.IsScalar() && v.Scalar() == "auto") {
            r.note(path, v);
            g.plausible_wheel_torque_n_m = 0.0;
            return;
          }
          const double x = r.number(v, path);
          if (k == "position_tolerance_m") g.position_tolerance_m = x;
          else if (k == "heading_tolerance_rad") g.heading_tolerance_rad = x;
          else if (k == "window_s") g.window_s = x;
          else if (k == "max_saturated_fraction") g.max_saturated_fraction = x;
          else if (k == "max_tilt_rad") g.max_tilt_rad = x;
          else if (k == "drift_window_s") g.drift_window_s = x;
          else if (k == "max_estimate_drift_per_h") g.max_estimate_drift_per_h = x;
          else if (k == "corridor_m" || k == "max_swing_rad") {
            if (!(std::isfinite(x) && x > 0.0)) r.fail(v, path, node_text(v), "must be > 0 (or off)");
            (k == "corridor_m" ? g.corridor_m : g.max_swing_rad) = x;
          }
          else {
            if (x == 0.0) r.fail(v, path, node_text(v), "must be > 0 (or auto)");
            g.plausible_wheel_torque_n_m = x;
          }
        });
}

void read_scenario(Reader& r, const YAML::Node& n, Scenario& sc, bool is_file) {
  if (is_file) {
    if (!n.IsMap()) r.fail(n, "(top level)", node_text(n), "must be a mapping of scenario keys");
    for (const char* req : {"reference", "initial_state", "duration_s"})
      if (!n[req]) {
        // a misspelt key (duraton_s) is named with the nearest one, before "is required"
        r.unknown_keys(n, "", kTopKeys);
        r.fail(n, req, "(missing)", "is required");
      }
    const YAML::Node ref = n["reference"];
    if (!ref.IsMap())
      r.fail(ref, "reference", node_text(ref), "must be a mapping with a type key");
    if (!ref["type"]) {
      r.unknown_keys(ref, "reference", all_reference_keys());
      r.fail(ref, "reference.type", "(missing)", "is required");
    }
  }
  // a scenario file without a disturbance: section has none (the paper's built-ins give theirs
  // explicitly); a section without `enabled` is on
  if (is_file && n.IsMap() && !n["disturbance"]) sc.disturbance.enabled = false;
  r.map(n, "", kTopKeys, [&](const std::string& k, const YAML::Node& v, const std::string& path) {
    if (k == "name") sc.name = r.text(v, path);
    else if (k == "plant_mode")
      sc.plant_mode = r.choice(v, path, {"dynamic", "kinematic"}) == "dynamic"
                          ? PlantMode::kDynamic
                          : PlantMode::kKinematic;
    else if (k == "duration_s") {
      sc.duration_auto = v.IsScalar() && v.Scalar() == "auto";
      if (sc.duration_auto) r.note(path, v);
      else sc.duration_s = r.number(v, path);
    }
    else if (k == "output_dt_s") sc.output_dt_s = r.number(v, path);
    else if (k == "robot") read_robot(r, v, path, sc.robot, sc.footprint);
    else if (k == "obstacles") read_obstacles(r, v, path, sc.obstacles);
    else if (k == "reference") read_reference(r, v, path, sc.reference);
    else if (k == "velocity_controller") read_velocity_controller(r, v, path, sc.velocity_controller);
    else if (k == "torque_controller") read_torque(r, v, path, sc.torque_controller);
    else if (k == "disturbance") read_disturbance(r, v, path, sc.disturbance);
    else if (k == "kinematic_disturbance")
      read_kinematic_disturbance(r, v, path, sc.kinematic_disturbance);
    else if (k == "initial_state") read_initial_state(r, v, path, sc.initial_state, is_file);
    else if (k == "control") read_control(r, v, path, sc.control);
    else if (k == "actuator_limits") read_limits(r, v, path, sc.actuator_limits);
    else if (k == "plant") read_plant(r, v, path, sc.plant);
    else if (k == "goal") read_goal(r, v, path, sc.goal);
    else if (k == "sensing") read_sensing(r, v, path, sc.sensing);
    else if (k == "actuator") read_actuator(r, v, path, sc.actuator);
    else read_integrator(r, v, path, sc.integrator);
  });
}

// builds {a: {b: value}} from "a.b" and a parsed value
YAML::Node nest(const std::string& key, const YAML::Node& value) {
  YAML::Node root = value;
  std::string k = key;
  for (;;) {
    const auto dot = k.rfind('.');
    YAML::Node m(YAML::NodeType::Map);
    m[dot == std::string::npos ? k : k.substr(dot + 1)] = root;
    root = m;
    if (dot == std::string::npos) break;
    k = k.substr(0, dot);
  }
  return root;
}

// attaches the location of the offending field (or its nearest recorded parent)
[[noreturn]] void relocate(const InvalidInput& e, const LocationMap& where,
                           const std::string& fallback) {
  // located in a file of its own (a samples CSV's row): kept
  if (e.where().line > 0 && !e.where().file.empty()) throw e;
  std::string f = e.field();
  for (;;) {
    auto it = where.find(f);
    if (it != where.end()) throw InvalidInput(e.field(), e.value(), e.rule(), it->second);
    const auto cut = f.find_last_of(".[");
    if (cut == std::string::npos) break;
    f = f.substr(0, cut);
  }
  throw InvalidInput(e.field(), e.value(), e.rule(), SourceLocation{fallback, 0, 0});
}

// The node of the effective scenario (scenario_to_yaml) at a dotted key; throws InvalidInput
// naming the first unknown part, with the nearest known key.
YAML::Node node_at(const Scenario& sc, const std::string& key) {
  YAML::Node cur = YAML::Load(scenario_to_yaml(sc));
  std::string path;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) {
    path += (path.empty() ? "" : ".") + part;
    if (!cur.IsMap() || !cur[part]) {
      std::vector<std::string> keys;
      if (cur.IsMap())
        for (auto it = cur.begin(); it != cur.end(); ++it) keys.push_back(it->first.Scalar());
      std::string rule = "unknown key";
      const std::string near = nearest(part, keys);
      if (!near.empty()) rule += " (did you mean '" + near + "'?)";
      throw InvalidInput(path, part, rule);
    }
    cur = cur[part];
  }
  return cur;
}

// KEY[i] names entry i (from 0) of a list-valued field, e.g. reference.goal[2]. Returns false
// for a key without a trailing [...]; throws InvalidInput for a malformed index.
bool split_index(const std::string& key, std::string& base, std::size_t& index) {
  if (key.empty() || key.back() != ']') return false;
  const auto open = key.rfind('[');
  if (open == std::string::npos || open == 0)
    throw InvalidInput(key, key, "an index must follow a key: KEY[i], e.g. reference.goal[0]");
  const std::string digits = key.substr(open + 1, key.size() - open - 2);
  if (digits.empty() || digits.size() > 6 ||
      !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
    throw InvalidInput(key, digits, "the index must be a whole number >= 0: KEY[i], e.g. reference.goal[0]");
  base = key.substr(0, open);
  index = static_cast<std::size_t>(std::stoul(digits));
  return true;
}

// The list at `base`; throws InvalidInput under `key` when it is not a list or has no entry
// `index`.
YAML::Node list_with_entry(const Scenario& sc, const std::string& key, const std::string& base,
                           std::size_t index) {
  YAML::Node cur;
  if (base == "reference.start" && sc.reference.kind == ReferenceKind::kManeuver &&
      !sc.reference.maneuver.start) {
    // an unset start is the initial_state pose (docs/scenarios.md): its entries can be set
    cur = YAML::Node(YAML::NodeType::Sequence);
    for (double v : {sc.initial_state.x_m, sc.initial_state.y_m, sc.initial_state.theta_rad})
      cur.push_back(format_number(v));
  } else {
    cur = node_at(sc, base);
  }
  if (!cur.IsSequence())
    throw InvalidInput(key, node_text(cur), "is not a list, so it has no entry [" + std::to_string(index) + "]");
  if (index >= cur.size())
    throw InvalidInput(key, node_text(cur),
                       "index " + std::to_string(index) + " is out of range (" + base + " has " +
                           std::to_string(cur.size()) + " entries, [0] to [" +
                           std::to_string(cur.size() - 1) + "])");
  return cur;
}

// The list at `base` with entry `index` replaced by `value`.
YAML::Node with_entry(const Scenario& sc, const std::string& key, const std::string& base,
                      std::size_t index, const YAML::Node& value) {
  const YAML::Node cur = list_with_entry(sc, key, base, index);
  YAML::Node seq(YAML::NodeType::Sequence);
  for (std::size_t i = 0; i < cur.size(); ++i) seq.push_back(i == index ? value : YAML::Clone(cur[i]));
  return seq;
}

void apply_layer(Scenario& sc, std::span<const Override> ov, LocationMap& where) {
  for (const Override& o : ov) {
    const std::string src = o.source.empty() ? "--set " + o.key + "=" + o.value : o.source;
    YAML::Node value;
    try {
      value = YAML::Load(o.value);
    } catch (const YAML::Exception& e) {
      throw InvalidInput(o.key, o.value, "is not valid YAML: " + e.msg, SourceLocation{src, 0, 0});
    }
    std::string key = o.key, base;
    std::size_t index = 0;
    YAML::Node whole = value;  // (a yaml-cpp Node is a handle: never assign into `value`)
    try {
      if (split_index(o.key, base, index)) {
        if (!value.IsScalar())
          throw InvalidInput(o.key, o.value, "an entry KEY[i] takes one value, not a list or map");
        whole.reset(with_entry(sc, o.key, base, index, value));
        key = base;
      }
    } catch (const InvalidInput& e) {
      throw InvalidInput(e.field(), e.value(), e.rule(), SourceLocation{src, 0, 0});
    }
    Reader r(src, true, where);
    read_scenario(r, nest(key, whole), sc, false);
  }
}

Scenario load(const YAML::Node& root, const std::string& source, std::span<const Override> ov,
              const std::string& default_name) {
  Scenario sc;
  sc.name = default_name;
  LocationMap where;
  try {
    Reader r(source, false, where);
    read_scenario(r, root, sc, true);
    apply_layer(sc, ov, where);
  } catch (const YAML::Exception& e) {
    // a yaml-cpp exception escaping the reader (a subscript on a scalar, a failed
    // conversion) is a bug in the reader's checks; it still ends as bad input, with the place
    throw InvalidInput("(scenario)", e.msg, "is not a valid scenario document",
                       SourceLocation{source, e.mark.line + 1, e.mark.column + 1});
  }
  try {
    sc.resolve_duration();
    sc.validate();
  } catch (const InvalidInput& e) {
    relocate(e, where, source);
  }
  return sc;
}

YAML::Node parse_yaml(const std::string& text, const std::string& source) {
  try {
    YAML::Node n = YAML::Load(text);
    return n;
  } catch (const YAML::Exception& e) {
    SourceLocation l{source, e.mark.is_null() ? 0 : e.mark.line + 1,
                     e.mark.is_null() ? 0 : e.mark.column + 1};
    // the offending source line is the value
    std::string line_text = "(end of file)";
    std::istringstream in(text);
    std::string line;
    for (int i = 0; std::getline(in, line); ++i) {
      if (i == l.line - 1 || (l.line == 0 && i == 0)) {
        line_text = line;
        break;
      }
    }
    throw InvalidInput("(document)", line_text, "malformed YAML: " + e.msg, l);
  }
}

}  // namespace

void apply_overrides(Scenario& sc, std::span<const Override> overrides) {
  LocationMap where;
  apply_layer(sc, overrides, where);
  try {
    sc.resolve_duration();
    sc.validate();
  } catch (const InvalidInput& e) {
    relocate(e, where, "");
  }
}

double scenario_number(const Scenario& sc, const std::string& key) {
  std::string base;
  std::size_t index = 0;
  YAML::Node cur;
  if (split_index(key, base, index)) {
    cur = list_with_entry(sc, key, base, index)[index];
  } else {
    cur = node_at(sc, key);
  }
  double v = 0.0;
  if (!cur.IsScalar() || !parse_number(cur.Scalar(), v))
    throw InvalidInput(key, node_text(cur), "is not a numeric field (only scalar numbers can be varied)");
  return v;
}

Override parse_override(const std::string& text) {
  // a NUL byte would cut the message (and YAML reads it as something else): shown as \x00
  const auto nul = text.find('\0');
  if (nul != std::string::npos) {
    std::string shown;
    for (char c : text) shown += c == '\0' ? std::string("\\x00") : std::string(1, c);
    throw InvalidInput("--set", shown,
                       "contains a NUL byte at character " + std::to_string(nul + 1) +
                           "; remove it");
  }
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InvalidInput("--set", text, "must have the form KEY=VALUE (e.g. robot.mass_kg=12)");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

Scenario load_scenario_text(const std::string& text, const std::string& source,
                            std::span<const Override> overrides) {
  return load(parse_yaml(text, source), source, overrides, "unnamed");
}

Scenario load_scenario_file(const std::string& path, std::span<const Override> overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in || fs::is_directory(path))
    throw InvalidInput("scenario", path, "cannot read file (missing or not a regular file)",
                       SourceLocation{path, 0, 0});
  std::ostringstream ss;
  ss << in.rdbuf();
  return load(parse_yaml(ss.str(), path), path, overrides, fs::path(path).stem().string());
}

}  // namespace nhtrack
