// The `reference:` section: its keys, its primitives and pieces, read and emitted.
#include <cmath>
#include <filesystem>
#include <limits>
#include <variant>

#include "yaml_reader.hpp"

namespace nhtrack::detail {
namespace {
namespace fs = std::filesystem;

const std::vector<std::string> kLineKeys = {"x0_m", "y0_m", "heading_rad", "speed_m_per_s"};
const std::vector<std::string> kArcKeys = {"center_x_m", "center_y_m", "radius_m",
                                           "speed_m_per_s", "direction", "theta0_rad"};
const std::vector<std::string> kTurnKeys = {"x0_m", "y0_m", "theta0_rad", "rate_rad_per_s"};
const std::vector<std::string> kHoldKeys = {"x_m", "y_m", "theta_rad"};
const std::vector<std::string> kParallelKeys = {"a_m", "b_m", "c_rad_per_s"};
const std::vector<std::string> kExpressionKeys = {"x", "y", "parameters", "reverse"};
const std::vector<std::string> kSamplesKeys = {"file", "columns", "max_heading_mismatch_rad",
                                               "max_speed_mismatch_m_per_s",
                                               "max_turn_rate_mismatch_rad_per_s"};
const std::vector<std::string> kWaypointsKeys = {
    "points",           "direction",          "max_speed_m_per_s",
    "max_accel_m_per_s2", "max_lateral_accel_m_per_s2", "max_jerk_m_per_s3"};
using NodeMap = std::map<std::string, YAML::Node>;

// --- expression, samples, waypoints: keys into their specs -------------------------------
void read_expression_key(Reader& r, const std::string& k, const YAML::Node& v,
                         const std::string& path, ExpressionSpec& e, NodeMap& nodes) {
  if (k == "x") e.x = r.text(v, path);
  else if (k == "y") e.y = r.text(v, path);
  else if (k == "reverse") e.reverse = r.boolean(v, path);
  else {
    // parameters: a mapping of names to numbers, merged by name
    r.note(path, v);
    if (!v.IsMap()) r.fail(v, path, node_text(v), "must be a mapping of names to numbers");
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string name = it->first.IsScalar() ? it->first.Scalar() : node_text(it->first);
      const std::string pf = path + "." + name;
      nodes[pf] = it->first;
      const double x = r.number(it->second, pf);
      auto at = std::find_if(e.parameters.begin(), e.parameters.end(),
                             [&](const auto& p) { return p.first == name; });
      if (at != e.parameters.end()) at->second = x;
      else e.parameters.emplace_back(name, x);
    }
  }
}

// a data file's path: relative to the scenario file's directory (an override's: the current
// directory), made absolute so that `show` output loads from anywhere
std::string data_path(const Reader& r, const std::string& file) {
  fs::path p(file);
  if (p.is_relative()) {
    const fs::path base = r.is_override() ? fs::current_path() : fs::path(r.source()).parent_path();
    p = base / p;
  }
  return fs::absolute(p).lexically_normal().string();
}

void read_samples_key(Reader& r, const std::string& k, const YAML::Node& v,
                      const std::string& path, SamplesSpec& s) {
  if (k == "file") s.file = data_path(r, r.text(v, path));
  else if (k == "columns")
    s.columns = r.choice(v, path, {"robot", "reference"}) == "robot" ? SampleColumns::kRobot
                                                                     : SampleColumns::kReference;
  else {
    // a NaN tolerance would switch the check off without a word
    const double x = r.number(v, path);
    if (std::isnan(x) || x < 0.0)
      r.fail(v, path, node_text(v), "must be >= 0 (.inf switches the check off)");
    if (k == "max_heading_mismatch_rad") s.max_heading_mismatch_rad = x;
    else if (k == "max_speed_mismatch_m_per_s") s.max_speed_mismatch_m_per_s = x;
    else s.max_turn_rate_mismatch_rad_per_s = x;
  }
}

void read_waypoints_key(Reader& r, const std::string& k, const YAML::Node& v,
                        const std::string& path, WaypointsSpec& w, NodeMap& nodes) {
  if (k == "points") {
    r.note(path, v);
    if (!v.IsSequence()) r.fail(v, path, node_text(v), "must be a list of [x, y] or [x, y, theta]");
    w.points.clear();
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string pf = path + "[" + std::to_string(i) + "]";
      nodes[pf] = v[i];
      const std::vector<double> p = r.numbers(v[i], pf, {2, 3});
      Waypoint wp{p[0], p[1], std::nullopt};
      if (p.size() == 3) wp.theta_rad = p[2];
      w.points.push_back(wp);
    }
  } else if (k == "direction") {
    w.reverse = r.choice(v, path, {"forward", "reverse"}) == "reverse";
  } else {
    const double x = r.number(v, path);
    if (k == "max_speed_m_per_s") w.max_speed_m_per_s = x;
    else if (k == "max_accel_m_per_s2") w.max_accel_m_per_s2 = x;
    else if (k == "max_lateral_accel_m_per_s2") w.max_lateral_accel_m_per_s2 = x;
    else w.max_jerk_m_per_s3 = x;
  }
}

// Runs f; an InvalidInput without a location is placed at the node of its field (or of the
// nearest parent field, or at n). A CSV error keeps the CSV's own location.
template <class F>
void located(Reader& r, const YAML::Node& n, const NodeMap& nodes, F&& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    if (!e.where().file.empty()) throw;
    std::string fld = e.field();
    for (;;) {
      auto it = nodes.find(fld);
      if (it != nodes.end()) r.fail(it->second, e.field(), e.value(), e.rule());
      const auto cut = fld.find_last_of(".[");
      if (cut == std::string::npos) break;
      fld = fld.substr(0, cut);
    }
    r.fail(n, e.field(), e.value(), e.rule());
  }
}

// the samples file must be readable (reported at the `file:` key, not in the CSV)
void check_file(Reader& r, const YAML::Node& n, const NodeMap& nodes, const std::string& f,
                const SamplesSpec& s) {
  std::error_code ec;
  if (fs::is_regular_file(s.file, ec)) return;
  auto it = nodes.find(f + ".file");
  r.fail(it != nodes.end() ? it->second : n, f + ".file", s.file,
         "cannot read file (missing or not a regular file)");
}


// reads one primitive's parameter key into p (already of the right alternative)
void read_primitive_key(Reader& r, const std::string& k, const YAML::Node& v,
                        const std::string& path, Primitive& p) {
  if (auto* l = std::get_if<LinePrimitive>(&p)) {
    const double x = r.number(v, path);
    if (k == "x0_m") l->x0_m = x;
    else if (k == "y0_m") l->y0_m = x;
    else if (k == "heading_rad") l->heading_rad = x;
    else l->speed_m_per_s = x;
  } else if (auto* a = std::get_if<ArcPrimitive>(&p)) {
    if (k == "direction") {
      a->ccw = r.choice(v, path, {"ccw", "cw"}) == "ccw";
      return;
    }
    const double x = r.number(v, path);
    if (k == "center_x_m") a->center_x_m = x;
    else if (k == "center_y_m") a->center_y_m = x;
    else if (k == "radius_m") a->radius_m = x;
    else if (k == "speed_m_per_s") a->speed_m_per_s = x;
    else a->theta0_rad = x;
  } else if (auto* t = std::get_if<TurnPrimitive>(&p)) {
    const double x = r.number(v, path);
    if (k == "x0_m") t->x0_m = x;
    else if (k == "y0_m") t->y0_m = x;
    else if (k == "theta0_rad") t->theta0_rad = x;
    else t->rate_rad_per_s = x;
  } else if (auto* h = std::get_if<HoldPrimitive>(&p)) {
    const double x = r.number(v, path);
    if (k == "x_m") h->x_m = x;
    else if (k == "y_m") h->y_m = x;
    else h->theta_rad = x;
  } else if (auto* q = std::get_if<ParallelPrimitive>(&p)) {
    const double x = r.number(v, path);
    if (k == "a_m") q->a_m = x;
    else if (k == "b_m") q->b_m = x;
    else q->c_rad_per_s = x;
  }
}

const std::vector<std::string> kPrimitiveNames = {"line",       "arc",     "turn",
                                                  "hold",       "parallel", "expression",
                                                  "samples",    "waypoints"};

const std::vector<std::string>& primitive_keys(const Primitive& p) {
  switch (p.index()) {
    case 0: return kLineKeys;
    case 1: return kArcKeys;
    case 2: return kTurnKeys;
    case 3: return kHoldKeys;
    case 4: return kParallelKeys;
    case 5: return kExpressionKeys;
    case 6: return kSamplesKeys;
    default: return kWaypointsKeys;
  }
}

Primitive primitive_of(const std::string& name) {
  if (name == "line") return LinePrimitive{};
  if (name == "arc") return ArcPrimitive{};
  if (name == "turn") return TurnPrimitive{};
  if (name == "hold") return HoldPrimitive{};
  if (name == "expression") return ExpressionPrimitive{};
  if (name == "samples") return SamplesPrimitive{};
  if (name == "waypoints") return WaypointsPrimitive{};
  return ParallelPrimitive{};
}

// one piece of type expression, samples or waypoints: its keys, then its compiled form
void read_custom_piece(Reader& r, const YAML::Node& pn, const std::string& pf, bool last,
                       Piece piece, std::vector<Piece>& out) {
  ExpressionSpec es;
  SamplesSpec ss;
  WaypointsSpec ws;
  NodeMap nodes;
  const bool bounded = !std::holds_alternative<ExpressionPrimitive>(piece.shape);
  if (bounded && pn["duration_s"])
    r.fail(pn["duration_s"], pf + ".duration_s", node_text(pn["duration_s"]),
           std::string("is set by the ") + primitive_name(piece.shape) +
               " themselves; remove it (a hold piece follows the last one)");
  r.map(pn, pf, with(primitive_keys(piece.shape), {"type", "duration_s"}),
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          nodes[path] = v;
          if (k == "type") return;
          if (k == "duration_s") piece.duration_s = r.number(v, path);
          else if (bounded && std::holds_alternative<SamplesPrimitive>(piece.shape))
            read_samples_key(r, k, v, path, ss);
          else if (bounded) read_waypoints_key(r, k, v, path, ws, nodes);
          else read_expression_key(r, k, v, path, es, nodes);
        });
  located(r, pn, nodes, [&] {
    if (std::holds_alternative<ExpressionPrimitive>(piece.shape)) {
      for (const char* key : {"x", "y"})
        if (!pn[key])
          r.fail(pn, pf + "." + key, "(missing)", "is required for an expression piece");
      const double horizon = last ? std::numeric_limits<double>::infinity() : piece.duration_s;
      piece.shape = ExpressionPrimitive{ExpressionCurve::compile(es, horizon, pf)};
      out.push_back(piece);
    } else if (std::holds_alternative<SamplesPrimitive>(piece.shape)) {
      if (!pn["file"]) r.fail(pn, pf + ".file", "(missing)", "is required for a samples piece");
      check_file(r, pn, nodes, pf, ss);
      for (const Piece& p : samples_pieces(SampledCurve::load(ss))) out.push_back(p);
    } else {
      if (!pn["points"])
        r.fail(pn, pf + ".points", "(missing)", "is required for a waypoints piece");
      const auto path = WaypointPath::build(ws, pf);
      out.push_back(Piece{WaypointsPrimitive{path}, path->duration_s()});
    }
  });
}

void read_pieces(Reader& r, const YAML::Node& n, const std::string& f, std::vector<Piece>& out) {
  r.note(f, n);
  if (!n.IsSequence() || n.size() == 0)
    r.fail(n, f, node_text(n), "must be a non-empty list of pieces");
  out.clear();
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node pn = n[i];
    const std::string pf = f + "[" + std::to_string(i) + "]";
    r.note(pf, pn);
    if (!pn.IsMap()) r.fail(pn, pf, node_text(pn), "must be a mapping");
    if (!pn["type"]) {
      std::vector<std::string> any = {"type", "duration_s"};
      for (const std::string& name : kPrimitiveNames)
        for (const std::string& key : primitive_keys(primitive_of(name)))
          if (std::find(any.begin(), any.end(), key) == any.end()) any.push_back(key);
      r.unknown_keys(pn, pf, any);
    }
    if (!pn["type"])
      r.fail(pn, pf + ".type", "(missing)",
             "is required (one of line, arc, turn, hold, parallel, expression, samples, "
             "waypoints)");
    const bool last = i + 1 == n.size();
    Piece piece{primitive_of(r.choice(pn["type"], pf + ".type", kPrimitiveNames)),
                std::numeric_limits<double>::infinity()};
    const bool parallel = std::holds_alternative<ParallelPrimitive>(piece.shape);
    r.unknown_keys(pn, pf, with(primitive_keys(piece.shape), {"type", "duration_s"}));
    if (piece.shape.index() >= 5) {
      const bool bounded = piece.shape.index() >= 6;
      if (!last && !bounded && !pn["duration_s"])
        r.fail(pn, pf + ".duration_s", "(missing)", "is required for every piece but the last");
      read_custom_piece(r, pn, pf, last, piece, out);
      // after the last sample or waypoint the reference holds the final pose
      if (last && bounded) {
        chain_headings(out);
        out.push_back(hold_after(out.back()));
      }
      continue;
    }
    if (!last && !parallel && !pn["duration_s"])
      r.fail(pn, pf + ".duration_s", "(missing)", "is required for every piece but the last");
    r.map(pn, pf, with(primitive_keys(piece.shape), {"type", "duration_s"}),
          [&](const std::string& k, const YAML::Node& v, const std::string& path) {
            if (k == "type") return;
            if (k == "duration_s") {
              piece.duration_s = r.number(v, path);
              return;
            }
            read_primitive_key(r, k, v, path, piece.shape);
          });
    // a parallel piece lasts pi/(2c) unless told otherwise
    if (parallel && !pn["duration_s"])
      piece.duration_s = std::get<ParallelPrimitive>(piece.shape).duration_s();
    out.push_back(piece);
  }
}

const std::vector<std::string> kReferenceTypes = {
    "line",      "circle",     "garage",  "parallel_parking", "fixed_pose",
    "piecewise", "expression", "samples", "waypoints", "maneuver"};

const std::vector<std::string> kManeuverKeys = {
    "planner",           "start",              "goal",
    "turning_radius_m",  "max_speed_m_per_s",  "max_accel_m_per_s2",
    "max_lateral_accel_m_per_s2", "max_jerk_m_per_s3",  "min_clearance_m",
    "obstacle_planner",  "plan_time_budget_s", "max_turn_rate_step_rad_per_s"};

void read_maneuver_key(Reader& r, const std::string& k, const YAML::Node& v, const std::string& path,
                       ManeuverSpec& m) {
  if (k == "planner") {
    m.planner = r.choice(v, path, {"reeds_shepp", "dubins"}) == "reeds_shepp"
                    ? ManeuverPlanner::kReedsShepp
                    : ManeuverPlanner::kDubins;
  } else if (k == "obstacle_planner") {
    m.obstacle_planner = r.choice(v, path, {"rrt_star", "informed_rrt_star"}) == "rrt_star"
                             ? ObstaclePlanner::kRrtStar
                             : ObstaclePlanner::kInformedRrtStar;
  } else if (k == "start" || k == "goal") {
    const auto p = r.numbers(v, path, {3});
    const std::array<double, 3> a{p[0], p[1], p[2]};
    if (k == "start") m.start = a;
    else m.goal = a;
  } else {
    const double x = r.number(v, path);
    if (k == "turning_radius_m") m.turning_radius_m = x;
    else if (k == "max_speed_m_per_s") m.max_speed_m_per_s = x;
    else if (k == "max_accel_m_per_s2") m.max_accel_m_per_s2 = x;
    else if (k == "max_lateral_accel_m_per_s2") m.max_lateral_accel_m_per_s2 = x;
    else if (k == "min_clearance_m") m.min_clearance_m = x;
    else if (k == "plan_time_budget_s") m.plan_time_budget_s = x;
    else if (k == "max_turn_rate_step_rad_per_s") m.max_turn_rate_step_rad_per_s = x;
    else m.max_jerk_m_per_s3 = x;
  }
}

void emit_maneuver_keys(YAML::Emitter& em, const ManeuverSpec& m) {
  em << YAML::Key << "planner" << YAML::Value << to_string(m.planner);
  auto vec = [&](const char* key, const std::array<double, 3>& p) {
    em << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << format_number(p[0])
       << format_number(p[1]) << format_number(p[2]) << YAML::EndSeq;
  };
  if (m.start) vec("start", *m.start);
  vec("goal", m.goal);
  emit_num(em, "turning_radius_m", m.turning_radius_m);
  emit_num(em, "max_speed_m_per_s", m.max_speed_m_per_s);
  emit_num(em, "max_accel_m_per_s2", m.max_accel_m_per_s2);
  emit_num(em, "max_lateral_accel_m_per_s2", m.max_lateral_accel_m_per_s2);
  emit_num(em, "max_jerk_m_per_s3", m.max_jerk_m_per_s3);
  emit_num(em, "max_turn_rate_step_rad_per_s", m.max_turn_rate_step_rad_per_s);
  // the obstacle-planning keys too, defaults included (show prints every effective key)
  emit_num(em, "min_clearance_m", m.min_clearance_m);
  em << YAML::Key << "obstacle_planner" << YAML::Value << to_string(m.obstacle_planner);
  emit_num(em, "plan_time_budget_s", m.plan_time_budget_s);
}

std::vector<std::string> reference_keys(ReferenceKind k) {
  switch (k) {
    case ReferenceKind::kLine: return with(kLineKeys, {"type"});
    case ReferenceKind::kCircle: return with(kArcKeys, {"type"});
    case ReferenceKind::kGarage: return {"type"};
    case ReferenceKind::kParallelParking: return with(kParallelKeys, {"type"});
    case ReferenceKind::kFixedPose: return with(kHoldKeys, {"type"});
    case ReferenceKind::kPiecewise: return {"type", "pieces"};
    case ReferenceKind::kExpression: return with(kExpressionKeys, {"type"});
    case ReferenceKind::kSamples: return with(kSamplesKeys, {"type"});
    case ReferenceKind::kWaypoints: return with(kWaypointsKeys, {"type"});
    case ReferenceKind::kManeuver: return with(kManeuverKeys, {"type"});
  }
  return {"type"};
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

// reads key k of the current kind into s (no type, no pieces)
void read_reference_key(Reader& r, const std::string& k, const YAML::Node& v,
                        const std::string& path, ReferenceSpec& s, NodeMap& nodes) {
  switch (s.kind) {
    case ReferenceKind::kExpression: return read_expression_key(r, k, v, path, s.expression, nodes);
    case ReferenceKind::kSamples: return read_samples_key(r, k, v, path, s.samples);
    case ReferenceKind::kWaypoints: return read_waypoints_key(r, k, v, path, s.waypoints, nodes);
    case ReferenceKind::kManeuver: return read_maneuver_key(r, k, v, path, s.maneuver);
    default: break;
  }
  Primitive p;
  switch (s.kind) {
    case ReferenceKind::kLine: p = s.line; break;
    case ReferenceKind::kCircle: p = s.circle; break;
    case ReferenceKind::kParallelParking: p = s.parallel; break;
    default: p = s.hold; break;
  }
  read_primitive_key(r, k, v, path, p);
  switch (s.kind) {
    case ReferenceKind::kLine: s.line = std::get<LinePrimitive>(p); break;
    case ReferenceKind::kCircle: s.circle = std::get<ArcPrimitive>(p); break;
    case ReferenceKind::kParallelParking: s.parallel = std::get<ParallelPrimitive>(p); break;
    default: s.hold = std::get<HoldPrimitive>(p); break;
  }
}

// A change of type keeps the keys an earlier layer set only if the new type has them (their
// values carry over); any other such key is an error, so that nothing is dropped silently.
void change_type(Reader& r, const YAML::Node& type_node, const std::string& f, ReferenceKind to,
                 ReferenceSpec& s) {
  const std::vector<std::string> keys = reference_keys(to);
  std::vector<std::string> foreign, shared;
  for (const auto& k : s.keys_set)
    (std::find(keys.begin(), keys.end(), k) != keys.end() ? shared : foreign).push_back(k);
  if (!foreign.empty()) {
    const bool one = foreign.size() == 1;
    r.fail(type_node, f + ".type", to_string(to),
           std::string("changes the type from ") + to_string(s.kind) + ", but " + joined(foreign) +
               (one ? " was" : " were") + " set for " + to_string(s.kind) + " and " +
               (one ? "does" : "do") + " not belong to " + to_string(to) +
               "; write the whole reference anew in the file, or leave " + (one ? "it" : "them") +
               " out");
  }
  YAML::Node old;
  if (!shared.empty()) {
    YAML::Emitter em;
    em << YAML::BeginMap;
    emit_reference(em, s);
    em << YAML::EndMap;
    old = YAML::Load(em.c_str())["reference"];
  }
  s.kind = to;
  LocationMap scratch;
  Reader carry(r.source(), true, scratch);
  NodeMap nodes;
  for (const auto& k : shared) read_reference_key(carry, k, old[k], f + "." + k, s, nodes);
  s.keys_set = shared;
}

}  // namespace

void read_reference(Reader& r, const YAML::Node& n, const std::string& f, ReferenceSpec& s) {
  bool fresh = false;  // a whole new reference: its required keys must be in this layer
  if (n.IsMap() && n["type"]) {
    const std::string t = r.choice(n["type"], f + ".type", kReferenceTypes);
    for (std::size_t i = 0; i < kReferenceTypes.size(); ++i) {
      const auto to = static_cast<ReferenceKind>(i);
      if (kReferenceTypes[i] != t || to == s.kind) continue;
      // a mapping with more than the type is a new reference; the type alone keeps the rest
      if (n.size() > 1) {
        s = ReferenceSpec{};
        s.kind = to;
        fresh = true;
      } else {
        change_type(r, n["type"], f, to, s);
      }
    }
  }
  NodeMap nodes;
  r.map(n, f, reference_keys(s.kind),
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          nodes[path] = v;
          if (k == "type") return;
          if (std::find(s.keys_set.begin(), s.keys_set.end(), k) == s.keys_set.end())
            s.keys_set.push_back(k);
          if (k == "pieces") return read_pieces(r, v, path, s.pieces);
          read_reference_key(r, k, v, path, s, nodes);
        });
  if (s.kind == ReferenceKind::kPiecewise && s.pieces.empty())
    r.fail(n, f + ".pieces", "(missing)", "is required when type is piecewise");
  // compile the custom kinds once their required keys are there (a file must give them)
  auto require = [&](std::initializer_list<const char*> keys) {
    bool all = true;
    for (const char* k : keys) {
      const bool has = std::find(s.keys_set.begin(), s.keys_set.end(), k) != s.keys_set.end();
      if (!has && (!r.is_override() || fresh))
        r.fail(n, f + "." + k, "(missing)",
               std::string("is required when type is ") + to_string(s.kind));
      all = all && has;
    }
    return all;
  };
  located(r, n, nodes, [&] {
    if (s.kind == ReferenceKind::kExpression && require({"x", "y"}))
      s.expression_curve =
          ExpressionCurve::compile(s.expression, std::numeric_limits<double>::infinity(), f);
    if (s.kind == ReferenceKind::kSamples && require({"file"})) {
      check_file(r, n, nodes, f, s.samples);
      s.samples_curve = SampledCurve::load(s.samples);
    }
    if (s.kind == ReferenceKind::kManeuver) (void)require({"goal"});
    if (s.kind == ReferenceKind::kWaypoints && require({"points"}))
      s.waypoints_path = WaypointPath::build(s.waypoints, f);
  });
}

namespace {
void emit_expression_keys(YAML::Emitter& em, const ExpressionSpec& e) {
  em << YAML::Key << "x" << YAML::Value << e.x;
  em << YAML::Key << "y" << YAML::Value << e.y;
  em << YAML::Key << "parameters" << YAML::Value << YAML::Flow << YAML::BeginMap;
  for (const auto& [name, v] : e.parameters) emit_num(em, name.c_str(), v);
  em << YAML::EndMap;
  em << YAML::Key << "reverse" << YAML::Value << e.reverse;
}

void emit_samples_keys(YAML::Emitter& em, const SamplesSpec& s) {
  em << YAML::Key << "file" << YAML::Value << s.file;
  em << YAML::Key << "columns" << YAML::Value << to_string(s.columns);
  emit_num(em, "max_heading_mismatch_rad", s.max_heading_mismatch_rad);
  emit_num(em, "max_speed_mismatch_m_per_s", s.max_speed_mismatch_m_per_s);
  emit_num(em, "max_turn_rate_mismatch_rad_per_s", s.max_turn_rate_mismatch_rad_per_s);
}

void emit_waypoints_keys(YAML::Emitter& em, const WaypointsSpec& w) {
  em << YAML::Key << "points" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const Waypoint& p : w.points) {
    em << YAML::Flow << YAML::BeginSeq << format_number(p.x_m) << format_number(p.y_m);
    if (p.theta_rad) em << format_number(*p.theta_rad);
    em << YAML::EndSeq;
  }
  em << YAML::EndSeq;
  em << YAML::Key << "direction" << YAML::Value << (w.reverse ? "reverse" : "forward");
  emit_num(em, "max_speed_m_per_s", w.max_speed_m_per_s);
  emit_num(em, "max_accel_m_per_s2", w.max_accel_m_per_s2);
  emit_num(em, "max_lateral_accel_m_per_s2", w.max_lateral_accel_m_per_s2);
  emit_num(em, "max_jerk_m_per_s3", w.max_jerk_m_per_s3);
}

void emit_primitive_keys(YAML::Emitter& em, const Primitive& p) {
  if (auto* e = std::get_if<ExpressionPrimitive>(&p))
    return emit_expression_keys(em, e->curve->spec());
  if (auto* sp = std::get_if<SamplesPrimitive>(&p)) return emit_samples_keys(em, sp->curve->spec());
  if (auto* wp = std::get_if<WaypointsPrimitive>(&p))
    return emit_waypoints_keys(em, wp->path->spec());
  if (auto* l = std::get_if<LinePrimitive>(&p)) {
    emit_num(em, "x0_m", l->x0_m);
    emit_num(em, "y0_m", l->y0_m);
    emit_num(em, "heading_rad", l->heading_rad);
    emit_num(em, "speed_m_per_s", l->speed_m_per_s);
  } else if (auto* a = std::get_if<ArcPrimitive>(&p)) {
    emit_num(em, "center_x_m", a->center_x_m);
    emit_num(em, "center_y_m", a->center_y_m);
    emit_num(em, "radius_m", a->radius_m);
    emit_num(em, "speed_m_per_s", a->speed_m_per_s);
    em << YAML::Key << "direction" << YAML::Value << (a->ccw ? "ccw" : "cw");
    emit_num(em, "theta0_rad", a->theta0_rad);
  } else if (auto* t = std::get_if<TurnPrimitive>(&p)) {
    emit_num(em, "x0_m", t->x0_m);
    emit_num(em, "y0_m", t->y0_m);
    emit_num(em, "theta0_rad", t->theta0_rad);
    emit_num(em, "rate_rad_per_s", t->rate_rad_per_s);
  } else if (auto* h = std::get_if<HoldPrimitive>(&p)) {
    emit_num(em, "x_m", h->x_m);
    emit_num(em, "y_m", h->y_m);
    emit_num(em, "theta_rad", h->theta_rad);
  } else if (auto* q = std::get_if<ParallelPrimitive>(&p)) {
    emit_num(em, "a_m", q->a_m);
    emit_num(em, "b_m", q->b_m);
    emit_num(em, "c_rad_per_s", q->c_rad_per_s);
  }
}
}  // namespace

void emit_reference(YAML::Emitter& em, const ReferenceSpec& rs) {
  em << YAML::Key << "reference" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "type" << YAML::Value << to_string(rs.kind);
  switch (rs.kind) {
    case ReferenceKind::kLine: emit_primitive_keys(em, rs.line); break;
    case ReferenceKind::kCircle: emit_primitive_keys(em, rs.circle); break;
    case ReferenceKind::kGarage: break;
    case ReferenceKind::kParallelParking: emit_primitive_keys(em, rs.parallel); break;
    case ReferenceKind::kFixedPose: emit_primitive_keys(em, rs.hold); break;
    case ReferenceKind::kExpression: emit_expression_keys(em, rs.expression); break;
    case ReferenceKind::kSamples: emit_samples_keys(em, rs.samples); break;
    case ReferenceKind::kWaypoints: emit_waypoints_keys(em, rs.waypoints); break;
    case ReferenceKind::kManeuver: emit_maneuver_keys(em, rs.maneuver); break;
    case ReferenceKind::kPiecewise:
      em << YAML::Key << "pieces" << YAML::Value << YAML::BeginSeq;
      for (std::size_t i = 0; i < rs.pieces.size(); ++i) {
        const Piece& p = rs.pieces[i];
        // the stretches of one samples file are one piece; samples and waypoints time themselves
        const auto* sp = std::get_if<SamplesPrimitive>(&p.shape);
        if (sp && sp->part > 0) continue;
        em << YAML::BeginMap;
        em << YAML::Key << "type" << YAML::Value << primitive_name(p.shape);
        const bool timed = !sp && !std::holds_alternative<WaypointsPrimitive>(p.shape);
        if (i + 1 < rs.pieces.size() && timed) emit_num(em, "duration_s", p.duration_s);
        emit_primitive_keys(em, p.shape);
        em << YAML::EndMap;
      }
      em << YAML::EndSeq;
      break;
  }
  em << YAML::EndMap;
}

std::vector<std::string> all_reference_keys() {
  std::vector<std::string> all;
  for (int k = 0; k <= static_cast<int>(ReferenceKind::kManeuver); ++k)
    for (const std::string& key : reference_keys(static_cast<ReferenceKind>(k)))
      if (std::find(all.begin(), all.end(), key) == all.end()) all.push_back(key);
  return all;
}

}  // namespace nhtrack::detail
