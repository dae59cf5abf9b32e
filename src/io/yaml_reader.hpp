// Internal: the YAML reader shared by the scenario sections. Each section of a scenario file
// (robot, reference, controllers, ...) is read by a read_* function with a Reader, which knows
// where each value came from and reports every problem as InvalidInput with FILE:LINE:COL.
#pragma once

#include "nhtrack/control/estimator.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"

namespace nhtrack::detail {

// A plain number, or a product/quotient of numbers and `pi` (e.g. 3*pi/2). False otherwise.
bool parse_number(const std::string& raw, double& out);
// The node as text for messages ("null" when absent; flow style for collections).
std::string node_text(const YAML::Node& n);
// base with `more` prepended
std::vector<std::string> with(std::vector<std::string> base, std::initializer_list<const char*> more);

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

  // The first key of the mapping n that is not in `allowed`, as InvalidInput "unknown key"
  // with the nearest allowed key (or the list of them). Called before any "(missing)" check,
  // so that a misspelt key (x_mx) is named, not the key it was meant to be (x_m).
  void unknown_keys(const YAML::Node& n, const std::string& field,
                    const std::vector<std::string>& allowed) const {
    if (!n.IsMap()) return;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const YAML::Node key = it->first;
      const std::string k = key.IsScalar() ? key.Scalar() : node_text(key);
      if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
      std::string rule = "unknown key";
      const std::string near = nearest(k, allowed);
      if (!near.empty()) rule += " (did you mean '" + near + "'?)";
      else {
        rule += "; valid keys:";
        for (std::size_t i = 0; i < allowed.size(); ++i) rule += (i ? ", " : " ") + allowed[i];
      }
      fail(key, field.empty() ? k : field + "." + k, k, rule);
    }
  }

  // visits each key of a mapping; unknown and duplicate keys are errors
  void map(const YAML::Node& n, const std::string& field, const std::vector<std::string>& allowed,
           const std::function<void(const std::string&, const YAML::Node&, const std::string&)>& f) {
    if (!n.IsMap()) fail(n, field.empty() ? "(top level)" : field, node_text(n), "must be a mapping");
    unknown_keys(n, field, allowed);
    std::set<std::string> seen;
    // keys in the order given by `allowed`, so that switches (type, model_friction) come first
    std::vector<std::pair<std::string, YAML::Node>> items;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const YAML::Node key = it->first;
      const std::string k = key.IsScalar() ? key.Scalar() : node_text(key);
      const std::string path = field.empty() ? k : field + "." + k;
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

// --- sections (one reader per top-level key) ---------------------------------------------
// every key that some reference type accepts (for a reference without its type)
std::vector<std::string> all_reference_keys();
void read_reference(Reader& r, const YAML::Node& n, const std::string& f, ReferenceSpec& s);
void emit_reference(YAML::Emitter& em, const ReferenceSpec& rs);

void read_velocity_controller(Reader& r, const YAML::Node& n, const std::string& f,
                              VelocityControllerSpec& s);
void read_torque(Reader& r, const YAML::Node& n, const std::string& f, AdaptiveTorqueParams& p);
void emit_velocity_controller(YAML::Emitter& em, const VelocityControllerSpec& vc);
// estimator: the estimator's values with their defaults derived (null: as given); derived:
// tc with its `auto` settings derived (null: they could not be, `auto` without a comment)
void emit_torque_controller(YAML::Emitter& em, const AdaptiveTorqueParams& tc,
                            const ResolvedEstimator* estimator = nullptr,
                            const AdaptiveTorqueParams* derived = nullptr);

void read_sensing(Reader& r, const YAML::Node& n, const std::string& f, SensingSpec& s);
void read_actuator(Reader& r, const YAML::Node& n, const std::string& f, ActuatorSpec& a);
void emit_sensing(YAML::Emitter& em, const SensingSpec& s);
void emit_actuator(YAML::Emitter& em, const ActuatorSpec& a);

void emit_num(YAML::Emitter& em, const char* key, double v);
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


}  // namespace nhtrack::detail
