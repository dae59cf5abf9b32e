#include "common.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "nhtrack/core/error.hpp"

namespace nhtrack::cli {

std::string fmt(double v, int prec) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", prec, v);
  return buf;
}

std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const std::filesystem::path p = std::filesystem::path(dir) / name;
    if (::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "";
}

Scenario load_with_plant(const std::string& scenario, const std::vector<std::string>& sets,
                         const std::string& plant) {
  std::vector<Override> ov;
  for (const auto& s : sets) ov.push_back(parse_override(s));
  return load_scenario(scenario, ov, plant,
                       [](const std::string& note) { std::cerr << "nhtrack: " << note << "\n"; });
}

int run_exit_code(const Summary& s, bool strict) {
  if (s.outcome == Outcome::kDiverged) return kExitDiverged;
  if (!strict) return kExitOk;
  if (s.outcome == Outcome::kCollided) return kExitCollided;
  if (s.outcome == Outcome::kNotConverged) return kExitNotConverged;
  if (!s.warnings.empty()) return kExitWarning;
  return kExitOk;
}

}  // namespace nhtrack::cli
