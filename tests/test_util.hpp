// Shared helpers for the tests: seeded random states and scenario loading.
#pragma once

#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/reference/reference.hpp"

namespace nhtrack::test {

inline std::string scenario_path(const std::string& name) {
  return std::string(NHTRACK_SOURCE_DIR) + "/scenarios/" + name + ".yaml";
}

// a file under tests/data
inline std::string test_data(const std::string& name) {
  return std::string(NHTRACK_SOURCE_DIR) + "/tests/data/" + name;
}

// (one definition for every test file: the test executable is a unity build)
inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline Scenario builtin(const std::string& name) { return load_scenario_file(scenario_path(name)); }

// The message of the InvalidInput that f throws, or "(accepted)" if it throws none.
inline std::string invalid_input_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "(accepted)";
}
// the built-ins that run in continuous time (not field_circle, field_park: sampled at 1 kHz
// with sensing, measured in test_robust_adaptation.cpp)
inline std::vector<std::string> continuous_builtins() {
  std::vector<std::string> out;
  for (const auto& n : builtin_scenario_names())
    if (builtin(n).control.rate_hz == 0.0) out.push_back(n);
  return out;
}

struct Rng {
  std::mt19937_64 gen;
  explicit Rng(unsigned long seed) : gen(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(gen); }
};

// pose after time h moving with constant (v, w) from q (exact unicycle solution)
inline Pose unicycle(const Pose& q, double v, double w, double h) {
  if (std::abs(w) < 1e-14)
    return {q.x + v * h * std::cos(q.theta), q.y + v * h * std::sin(q.theta), q.theta};
  const double th = q.theta + w * h;
  return {q.x + v / w * (std::sin(th) - std::sin(q.theta)),
          q.y - v / w * (std::cos(th) - std::cos(q.theta)), th};
}

}  // namespace nhtrack::test
