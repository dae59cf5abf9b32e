// Built-in scenarios: the files shipped in scenarios/, found at run time.
#include <algorithm>
#include <filesystem>

#include "../core/data_dir.hpp"
#include "yaml_reader.hpp"

namespace nhtrack {
namespace fs = std::filesystem;

std::vector<std::string> builtin_scenario_names() {
  return {"line", "garage", "parallel", "circle", "regulation", "figure_eight", "waypoints_loop",
          "park_parallel", "park_garage", "park_slot", "park_bay", "dock", "field_circle", "field_park", "excite"};
}

std::string builtin_scenario_dir() {
  return detail::find_data_dir("NHTRACK_SCENARIO_DIR", "scenarios", "parallel.yaml");
}

std::string resolve_scenario(const std::string& arg, std::string* note) {
  std::error_code ec;
  const bool is_builtin = [&] {
    const auto n = builtin_scenario_names();
    return std::find(n.begin(), n.end(), arg) != n.end();
  }();
  // only a regular file shadows a built-in (not, say, an output directory named like one)
  if (fs::is_regular_file(arg, ec)) {
    if (is_builtin && note)
      *note = "using the file " + fs::absolute(arg, ec).lexically_normal().string() +
              ", not the built-in scenario '" + arg + "'";
    return arg;
  }
  if (!is_builtin && fs::exists(arg, ec)) return arg;  // the loader says what is wrong with it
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
