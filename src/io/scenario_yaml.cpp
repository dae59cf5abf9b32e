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

#include "../core/data_dir.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"


namespace nhtrack {
namespace fs = std::filesystem;

std::string nearest(const std::string& word, std::span<const std::string> candidates) {
  auto dist = [](const std::string& a, const std::string& b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
      }
      std::swap(prev, cur);
    }
    return prev[b.size()];
  };
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    std::size_t d = dist(word, c);
    // a prefix match (e.g. "mass" for "mass_kg") counts as close
    if (c.rfind(word, 0) == 0 || word.rfind(c, 0) == 0) d = std::min<std::size_t>(d, 1);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  return best_d <= limit ? best : "";
}

namespace {

// --- numbers: plain, or products/quotients of numbers and pi -----------------------------
bool parse_number(const std::string& raw, double& out) {
  std::string s;
  for (char c : raw)
    if (!std::isspace(static_cast<unsigned char>(c))) s += c;
  if (s.empty()) return false;
  if (s.find_first_of("xX") != std::string::npos) return false;  // no hexadecimal
  {
    const char* b = s.c_str();
    char* e = nullptr;
    const double v = std::strtod(b, &e);
    if (e && *e == '\0' && e != b) {
      out = v;
      return true;
    }
  }
  if (s == ".inf" || s == "+.inf") return out = std::numeric_limits<double>::infinity(), true;
  if (s == "-.inf") return out = -std::numeric_limits<double>::infinity(), true;
  if (s == ".nan" || s == ".NaN") return out = std::numeric_limits<double>::quiet_NaN(), true;
  std::size_t i = 0;
  auto factor = [&](double& f) {
    double sign = 1.0;
    while (i < s.size() && (s[i] == '-' || s[i] == '+')) sign *= (s[i++] == '-') ? -1.0 : 1.0;
    if (s.compare(i, 2, "pi") == 0) {
      i += 2;
      f = sign * kPi;
      return true;
    }
    const char* b = s.c_str() + i;
    char* e = nullptr;
    const double v = std::strtod(b, &e);
    if (e == b) return false;
    i += static_cast<std::size_t>(e - b);
    f = sign * v;
    return true;
  };
  double acc = 0.0;
  if (!factor(acc)) return false;
  while (i < s.size()) {
    const char op = s[i++];
    double f = 0.0;
    if ((op != '*' && op != '/') || !factor(f)) return false;
    acc = op == '*' ? acc * f : acc / f;
  }
  out = acc;
  return true;
}

std::string node_text(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter em;
  em << YAML::Flow << n;
  return em.c_str();
}

using LocationMap = std::map<std::string, SourceLocation>;

// Reads YAML nodes into scenario fields; knows where each field came from.
class Reader {
 public:
  Reader(std::string source, bool is_override, LocationMap& where)
      : source_(std::move(source)), is_override_(is_override), where_(where) {}

  SourceLocation loc(const YAML::Node& n) const {
    if (is_override_) return {source_, 0, 0};
    const YAML::Mark m = n.Mark();
    if (m.is_null()) return {source_, 0, 0};
    return {source_, m.line + 1, m.column + 1};
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& field, const std::string& value,
                         const std::string& rule) const {
    throw InvalidInput(field, value, rule, loc(n));
  }
  void note(const std::string& field, const YAML::Node& n) { where_[field] = loc(n); }

  double number(const YAML::Node& n, const std::string& field) {
    note(field, n);
    double v = 0.0;
    if (!n.IsScalar() || !parse_number(n.Scalar(), v))
      fail(n, field, node_text(n), "must be a number (digits, or a product/quotient with pi)");
    return v;
  }
  long integer(const YAML::Node& n, const std::string& field) {
    const double v = number(n, field);
    if (!(std::isfinite(v) && v == std::floor(v) && std::abs(v) < 9e15))
      fail(n, field, node_text(n), "must be an integer");
    return static_cast<long>(v);
  }
  bool boolean(const YAML::Node& n, const std::string& field) {
    note(field, n);
    if (n.IsScalar()) {
      const std::string& s = n.Scalar();
      if (s == "true" || s == "True" || s == "yes" || s == "on") return true;
      if (s == "false" || s == "False" || s == "no" || s == "off") return false;
    }
    fail(n, field, node_text(n), "must be true or false");
  }
  std::string text(const YAML::Node& n, const std::string& field) {
    note(field, n);
    if (!n.IsScalar()) fail(n, field, node_text(n), "must be a string");
    return n.Scalar();
  }
  std::string choice(const YAML::Node& n, const std::string& field,
                     const std::vector<std::string>& options) {
    const std::string s = text(n, field);
    if (std::find(options.begin(), options.end(), s) != options.end()) return s;
    std::string rule = "must be one of";
    for (std::size_t i = 0; i < options.size(); ++i) rule += (i ? ", " : " ") + options[i];
    const std::string near = nearest(s, options);
    if (!near.empty()) rule += " (did you mean '" + near + "'?)";
    fail(n, field, s, rule);
  }
  // list of numbers with one of the given lengths
  std::vector<double> numbers(const YAML::Node& n, const std::string& field,
                              std::initializer_list<std::size_t> sizes) {
    note(field, n);
    if (!n.IsSequence()) fail(n, field, node_text(n), "must be a list of numbers");
    std::vector<double> v;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const YAML::Node e = n[i];
      double x = 0.0;
      if (!e.IsScalar() || !parse_number(e.Scalar(), x))
        fail(e, field + "[" + std::to_string(i) + "]", node_text(e), "must be a number");
      v.push_back(x);
    }
    if (std::find(sizes.begin(), sizes.end(), v.size()) == sizes.end()) {
      std::string rule = "must have ";
      std::size_t k = 0;
      for (std::size_t s : sizes) rule += (k++ ? " or " : "") + std::to_string(s);
      fail(n, field, node_text(n), rule + " entries (has " + std::to_string(v.size()) + ")");
    }
    return v;
  }
  // square matrix of size m: a diagonal list of m numbers, or m lists of m numbers
  Eigen::MatrixXd square(const YAML::Node& n, const std::string& field, int m) {
    note(field, n);
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(m, m);
    if (n.IsSequence() && n.size() > 0 && n[0].IsSequence()) {
      if (static_cast<int>(n.size()) != m)
        fail(n, field, node_text(n), "must have " + std::to_string(m) + " rows");
      for (int i = 0; i < m; ++i) {
        const auto row = numbers(n[i], field + "[" + std::to_string(i) + "]",
                                 {static_cast<std::size_t>(m)});
        for (int j = 0; j < m; ++j) out(i, j) = row[static_cast<std::size_t>(j)];
      }
      return out;
    }
    const auto d = numbers(n, field, {static_cast<std::size_t>(m)});
    for (int i = 0; i < m; ++i) out(i, i) = d[static_cast<std::size_t>(i)];
    return out;
  }
  Eigen::MatrixXd rect(const YAML::Node& n, const std::string& field, int rows, int cols) {
    note(field, n);
    if (!n.IsSequence() || static_cast<int>(n.size()) != rows)
      fail(n, field, node_text(n), "must be " + std::to_string(rows) + " lists of " +
                                       std::to_string(cols) + " numbers");
    Eigen::MatrixXd out(rows, cols);
    for (int i = 0; i < rows; ++i) {
      const auto row = numbers(n[i], field + "[" + std::to_string(i) + "]",
                               {static_cast<std::size_t>(cols)});
      for (int j = 0; j < cols; ++j) out(i, j) = row[static_cast<std::size_t>(j)];
    }
    return out;
  }

  // visits each key of a mapping; unknown and duplicate keys are errors
  void map(const YAML::Node& n, const std::string& field, const std::vector<std::string>& allowed,
           const std::function<void(const std::string&, const YAML::Node&, const std::string&)>& f) {
    if (!n.IsMap()) fail(n, field.empty() ? "(top level)" : field, node_text(n), "must be a mapping");
    std::set<std::string> seen;
    // keys in the order given by `allowed`, so that switches (type, model_friction) come first
    std::vector<std::pair<std::string, YAML::Node>> items;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const YAML::Node key = it->first;
      const std::string k = key.IsScalar() ? key.Scalar() : node_text(key);
      const std::string path = field.empty() ? k : field + "." + k;
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
        std::string rule = "unknown key";
        const std::string near = nearest(k, allowed);
        if (!near.empty()) rule += " (did you mean '" + near + "'?)";
        else {
          rule += "; valid keys:";
          for (std::size_t i = 0; i < allowed.size(); ++i) rule += (i ? ", " : " ") + allowed[i];
        }
        fail(key, path, k, rule);
      }
      if (!seen.insert(k).second) fail(key, path, k, "duplicate key");
      items.emplace_back(k, it->second);
    }
    // YAML::Node assignment writes through to the tree, so sort indices, not nodes
    std::vector<std::size_t> order(items.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    auto rank = [&](std::size_t i) {
      return std::find(allowed.begin(), allowed.end(), items[i].first) - allowed.begin();
    };
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return rank(a) < rank(b); });
    for (std::size_t i : order)
      f(items[i].first, items[i].second, field.empty() ? items[i].first : field + "." + items[i].first);
  }

  const std::string& source() const { return source_; }
  bool is_override() const { return is_override_; }

 private:
  std::string source_;
  bool is_override_;
  LocationMap& where_;
};

// --- sections ----------------------------------------------------------------------------
void read_robot(Reader& r, const YAML::Node& n, const std::string& f, RobotParams& p) {
  r.map(n, f,
        {"mass_kg", "yaw_inertia_kg_m2", "wheel_radius_m", "half_track_m", "friction_v_n_s_per_m",
         "friction_w_n_m_s"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          double x = r.number(v, path);
          if (k == "mass_kg") p.mass_kg = x;
          else if (k == "yaw_inertia_kg_m2") p.yaw_inertia_kg_m2 = x;
          else if (k == "wheel_radius_m") p.wheel_radius_m = x;
          else if (k == "half_track_m") p.half_track_m = x;
          else if (k == "friction_v_n_s_per_m") p.friction_v_n_s_per_m = x;
          else p.friction_w_n_m_s = x;
        });
}

const std::vector<std::string> kLineKeys = {"x0_m", "y0_m", "heading_rad", "speed_m_per_s"};
const std::vector<std::string> kArcKeys = {"center_x_m", "center_y_m", "radius_m",
                                           "speed_m_per_s", "direction", "theta0_rad"};
const std::vector<std::string> kTurnKeys = {"x0_m", "y0_m", "theta0_rad", "rate_rad_per_s"};
const std::vector<std::string> kHoldKeys = {"x_m", "y_m", "theta_rad"};
const std::vector<std::string> kParallelKeys = {"a_m", "b_m", "c_rad_per_s"};

std::vector<std::string> with(std::vector<std::string> base, std::initializer_list<const char*> more) {
  std::vector<std::string> out;
  for (const char* m : more) out.emplace_back(m);
  out.insert(out.end(), base.begin(), base.end());
  return out;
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

const std::vector<std::string> kPrimitiveNames = {"line", "arc", "turn", "hold", "parallel"};

const std::vector<std::string>& primitive_keys(const Primitive& p) {
  switch (p.index()) {
    case 0: return kLineKeys;
    case 1: return kArcKeys;
    case 2: return kTurnKeys;
    case 3: return kHoldKeys;
    default: return kParallelKeys;
  }
}

Primitive primitive_of(const std::string& name) {
  if (name == "line") return LinePrimitive{};
  if (name == "arc") return ArcPrimitive{};
  if (name == "turn") return TurnPrimitive{};
  if (name == "hold") return HoldPrimitive{};
  return ParallelPrimitive{};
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
    if (!pn["type"]) r.fail(pn, pf + ".type", "(missing)", "is required (one of line, arc, turn, hold, parallel)");
    const bool last = i + 1 == n.size();
    Piece piece{primitive_of(r.choice(pn["type"], pf + ".type", kPrimitiveNames)),
                std::numeric_limits<double>::infinity()};
    const bool parallel = std::holds_alternative<ParallelPrimitive>(piece.shape);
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

const std::vector<std::string> kReferenceTypes = {"line",       "circle",     "garage",
                                                  "parallel_parking", "fixed_pose", "piecewise"};

std::vector<std::string> reference_keys(ReferenceKind k) {
  switch (k) {
    case ReferenceKind::kLine: return with(kLineKeys, {"type"});
    case ReferenceKind::kCircle: return with(kArcKeys, {"type"});
    case ReferenceKind::kGarage: return {"type"};
    case ReferenceKind::kParallelParking: return with(kParallelKeys, {"type"});
    case ReferenceKind::kFixedPose: return with(kHoldKeys, {"type"});
    case ReferenceKind::kPiecewise: return {"type", "pieces"};
  }
  return {"type"};
}

void read_reference(Reader& r, const YAML::Node& n, const std::string& f, ReferenceSpec& s) {
  if (n.IsMap() && n["type"]) {
    const std::string t = r.choice(n["type"], f + ".type", kReferenceTypes);
    for (std::size_t i = 0; i < kReferenceTypes.size(); ++i)
      if (kReferenceTypes[i] == t) s.kind = static_cast<ReferenceKind>(i);
  }
  r.map(n, f, reference_keys(s.kind),
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "type") return;
          if (k == "pieces") return read_pieces(r, v, path, s.pieces);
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
        });
  if (s.kind == ReferenceKind::kPiecewise && s.pieces.empty())
    r.fail(n, f + ".pieces", "(missing)", "is required when type is piecewise");
}

void read_velocity_controller(Reader& r, const YAML::Node& n, const std::string& f,
                              VelocityControllerSpec& s) {
  if (n.IsMap() && n["type"]) {
    s.kind = r.choice(n["type"], f + ".type", {"paper", "kanayama"}) == "paper"
                 ? VelocityControllerKind::kPaper
                 : VelocityControllerKind::kKanayama;
  }
  const std::vector<std::string> keys =
      s.kind == VelocityControllerKind::kPaper
          ? std::vector<std::string>{"type", "k0_per_s", "k1_per_s", "epsilon", "gamma", "t0_s"}
          : std::vector<std::string>{"type", "kx_per_s", "ky_per_m2", "ktheta_per_m"};
  r.map(n, f, keys, [&](const std::string& k, const YAML::Node& v, const std::string& path) {
    if (k == "type") return;
    const double x = r.number(v, path);
    if (k == "k0_per_s") s.paper.k0_per_s = x;
    else if (k == "k1_per_s") s.paper.k1_per_s = x;
    else if (k == "epsilon") s.paper.epsilon = x;
    else if (k == "gamma") s.paper.gamma = x;
    else if (k == "t0_s") s.paper.t0_s = x;
    else if (k == "kx_per_s") s.kanayama.kx_per_s = x;
    else if (k == "ky_per_m2") s.kanayama.ky_per_m2 = x;
    else s.kanayama.ktheta_per_m = x;
  });
}

void read_torque(Reader& r, const YAML::Node& n, const std::string& f, AdaptiveTorqueParams& p) {
  r.map(n, f,
        {"adaptive", "model_friction", "kp", "gamma", "p", "e", "f", "theta_hat0", "tau_m_hat0"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          const int np = p.num_params();
          if (k == "adaptive") p.adaptive = r.boolean(v, path);
          else if (k == "model_friction") {
            p.model_friction = r.boolean(v, path);
            if (!p.model_friction) p.theta_hat0.tail<2>().setZero();
          } else if (k == "kp") p.kp = r.square(v, path, 2);
          else if (k == "gamma") {
            p.gamma = Mat4::Identity();
            p.gamma.topLeftCorner(np, np) = r.square(v, path, np);
          } else if (k == "p") p.p = r.square(v, path, 3);
          else if (k == "e") p.e = r.rect(v, path, 3, 3);
          else if (k == "f") p.f = r.rect(v, path, 2, 3);
          else if (k == "theta_hat0") {
            const auto t = r.numbers(v, path, {static_cast<std::size_t>(np)});
            p.theta_hat0.setZero();
            for (int i = 0; i < np; ++i) p.theta_hat0(i) = t[static_cast<std::size_t>(i)];
          } else {
            const auto t = r.numbers(v, path, {3});
            p.tau_m_hat0 = Vec3(t[0], t[1], t[2]);
          }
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
          if (k == "method")
            o.kind = r.choice(v, path, {"dopri5", "rk4"}) == "dopri5" ? IntegratorKind::kDopri5
                                                                      : IntegratorKind::kRk4;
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
    "control",       "actuator_limits",    "plant"};

void read_control(Reader& r, const YAML::Node& n, const std::string& f, ControlOptions& c) {
  r.map(n, f, {"rate_hz"}, [&](const std::string&, const YAML::Node& v, const std::string& path) {
    if (v.IsScalar() && v.Scalar() == "continuous") {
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

void read_scenario(Reader& r, const YAML::Node& n, Scenario& sc, bool is_file) {
  if (is_file) {
    if (!n.IsMap()) r.fail(n, "(top level)", node_text(n), "must be a mapping of scenario keys");
    for (const char* req : {"reference", "initial_state", "duration_s"})
      if (!n[req]) r.fail(n, req, "(missing)", "is required");
    if (!n["reference"]["type"])
      r.fail(n["reference"], "reference.type", "(missing)", "is required");
  }
  r.map(n, "", kTopKeys, [&](const std::string& k, const YAML::Node& v, const std::string& path) {
    if (k == "name") sc.name = r.text(v, path);
    else if (k == "plant_mode")
      sc.plant_mode = r.choice(v, path, {"dynamic", "kinematic"}) == "dynamic"
                          ? PlantMode::kDynamic
                          : PlantMode::kKinematic;
    else if (k == "duration_s") sc.duration_s = r.number(v, path);
    else if (k == "output_dt_s") sc.output_dt_s = r.number(v, path);
    else if (k == "robot") read_robot(r, v, path, sc.robot);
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

void apply_layer(Scenario& sc, std::span<const Override> ov, LocationMap& where) {
  for (const Override& o : ov) {
    const std::string src = "--set " + o.key + "=" + o.value;
    YAML::Node value;
    try {
      value = YAML::Load(o.value);
    } catch (const YAML::Exception& e) {
      throw InvalidInput(o.key, o.value, "is not valid YAML: " + e.msg, SourceLocation{src, 0, 0});
    }
    Reader r(src, true, where);
    read_scenario(r, nest(o.key, value), sc, false);
  }
}

Scenario load(const YAML::Node& root, const std::string& source, std::span<const Override> ov,
              const std::string& default_name) {
  Scenario sc;
  sc.name = default_name;
  LocationMap where;
  {
    Reader r(source, false, where);
    read_scenario(r, root, sc, true);
  }
  apply_layer(sc, ov, where);
  try {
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
    sc.validate();
  } catch (const InvalidInput& e) {
    relocate(e, where, "");
  }
}

double scenario_number(const Scenario& sc, const std::string& key) {
  const YAML::Node root = YAML::Load(scenario_to_yaml(sc));
  YAML::Node cur = root;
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
  double v = 0.0;
  if (!cur.IsScalar() || !parse_number(cur.Scalar(), v))
    throw InvalidInput(key, node_text(cur), "is not a numeric field (only scalar numbers can be varied)");
  return v;
}

Override parse_override(const std::string& text) {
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

// --- emission ----------------------------------------------------------------------------
namespace {

void emit_num(YAML::Emitter& em, const char* key, double v) {
  em << YAML::Key << key << YAML::Value << format_number(v);
}

template <class M>
void emit_matrix(YAML::Emitter& em, const char* key, const M& m) {
  em << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < m.rows(); ++i) {
    em << YAML::Flow << YAML::BeginSeq;
    for (int j = 0; j < m.cols(); ++j) em << format_number(m(i, j));
    em << YAML::EndSeq;
  }
  em << YAML::EndSeq;
}

template <class V>
void emit_vector(YAML::Emitter& em, const char* key, const V& v, int n) {
  em << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < n; ++i) em << format_number(v(i));
  em << YAML::EndSeq;
}

void emit_primitive_keys(YAML::Emitter& em, const Primitive& p) {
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

std::string scenario_to_yaml(const Scenario& sc) {
  YAML::Emitter em;
  em << YAML::BeginMap;
  em << YAML::Key << "name" << YAML::Value << sc.name;
  em << YAML::Key << "plant_mode" << YAML::Value << to_string(sc.plant_mode);
  emit_num(em, "duration_s", sc.duration_s);
  emit_num(em, "output_dt_s", sc.output_dt_s);

  em << YAML::Key << "robot" << YAML::Value << YAML::BeginMap;
  emit_num(em, "mass_kg", sc.robot.mass_kg);
  emit_num(em, "yaw_inertia_kg_m2", sc.robot.yaw_inertia_kg_m2);
  emit_num(em, "wheel_radius_m", sc.robot.wheel_radius_m);
  emit_num(em, "half_track_m", sc.robot.half_track_m);
  emit_num(em, "friction_v_n_s_per_m", sc.robot.friction_v_n_s_per_m);
  emit_num(em, "friction_w_n_m_s", sc.robot.friction_w_n_m_s);
  em << YAML::EndMap;

  const ReferenceSpec& rs = sc.reference;
  em << YAML::Key << "reference" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "type" << YAML::Value << to_string(rs.kind);
  switch (rs.kind) {
    case ReferenceKind::kLine: emit_primitive_keys(em, rs.line); break;
    case ReferenceKind::kCircle: emit_primitive_keys(em, rs.circle); break;
    case ReferenceKind::kGarage: break;
    case ReferenceKind::kParallelParking: emit_primitive_keys(em, rs.parallel); break;
    case ReferenceKind::kFixedPose: emit_primitive_keys(em, rs.hold); break;
    case ReferenceKind::kPiecewise:
      em << YAML::Key << "pieces" << YAML::Value << YAML::BeginSeq;
      for (std::size_t i = 0; i < rs.pieces.size(); ++i) {
        const Piece& p = rs.pieces[i];
        em << YAML::BeginMap;
        em << YAML::Key << "type" << YAML::Value << primitive_name(p.shape);
        if (i + 1 < rs.pieces.size()) emit_num(em, "duration_s", p.duration_s);
        emit_primitive_keys(em, p.shape);
        em << YAML::EndMap;
      }
      em << YAML::EndSeq;
      break;
  }
  em << YAML::EndMap;

  const VelocityControllerSpec& vc = sc.velocity_controller;
  em << YAML::Key << "velocity_controller" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "type" << YAML::Value << to_string(vc.kind);
  if (vc.kind == VelocityControllerKind::kPaper) {
    emit_num(em, "k0_per_s", vc.paper.k0_per_s);
    emit_num(em, "k1_per_s", vc.paper.k1_per_s);
    emit_num(em, "epsilon", vc.paper.epsilon);
    emit_num(em, "gamma", vc.paper.gamma);
    emit_num(em, "t0_s", vc.paper.t0_s);
  } else {
    emit_num(em, "kx_per_s", vc.kanayama.kx_per_s);
    emit_num(em, "ky_per_m2", vc.kanayama.ky_per_m2);
    emit_num(em, "ktheta_per_m", vc.kanayama.ktheta_per_m);
  }
  em << YAML::EndMap;

  const AdaptiveTorqueParams& tc = sc.torque_controller;
  const int np = tc.num_params();
  em << YAML::Key << "torque_controller" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "adaptive" << YAML::Value << tc.adaptive;
  em << YAML::Key << "model_friction" << YAML::Value << tc.model_friction;
  emit_matrix(em, "kp", tc.kp);
  emit_matrix(em, "gamma", Eigen::MatrixXd(tc.gamma.topLeftCorner(np, np)));
  emit_matrix(em, "p", tc.p);
  emit_matrix(em, "e", tc.e);
  emit_matrix(em, "f", tc.f);
  emit_vector(em, "theta_hat0", tc.theta_hat0, np);
  emit_vector(em, "tau_m_hat0", tc.tau_m_hat0, 3);
  em << YAML::EndMap;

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
     << (sc.control.rate_hz > 0.0 ? format_number(sc.control.rate_hz) : std::string("continuous"))
     << YAML::EndMap;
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

  em << YAML::EndMap;
  return std::string(em.c_str()) + "\n";
}

// --- built-ins ---------------------------------------------------------------------------
std::vector<std::string> builtin_scenario_names() {
  return {"line", "garage", "parallel", "circle", "regulation"};
}

std::string builtin_scenario_dir() {
  return detail::find_data_dir("NHTRACK_SCENARIO_DIR", "scenarios", "parallel.yaml");
}

std::string resolve_scenario(const std::string& arg) {
  std::error_code ec;
  if (fs::exists(arg, ec)) return arg;
  const auto names = builtin_scenario_names();
  if (std::find(names.begin(), names.end(), arg) != names.end()) {
    const std::string dir = builtin_scenario_dir();
    if (dir.empty())
      throw InvalidInput("scenario", arg,
                         "is a built-in name but no scenario directory was found; set "
                         "NHTRACK_SCENARIO_DIR to the project's scenarios/ folder");
    return dir + "/" + arg + ".yaml";
  }
  std::string rule = "is neither an existing file nor a built-in scenario (";
  for (std::size_t i = 0; i < names.size(); ++i) rule += (i ? ", " : "") + names[i];
  rule += ")";
  const std::string near = nearest(arg, names);
  if (!near.empty()) rule += "; did you mean '" + near + "'?";
  throw InvalidInput("scenario", arg, rule);
}

}  // namespace nhtrack
