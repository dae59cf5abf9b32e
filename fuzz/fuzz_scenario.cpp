// libFuzzer target: the scenario loader (YAML text -> Scenario, with validation, as
// `nhtrack validate` and `nhtrack run --set` do it). Lines "#set KEY=VALUE" in the input
// (YAML comments, so the rest still parses) are also applied as --set overrides. Bad input
// must end as InvalidInput; any other exception, a crash or a sanitizer report is a finding.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    std::vector<nhtrack::Override> overrides;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);)
      if (line.rfind("#set ", 0) == 0) overrides.push_back(nhtrack::parse_override(line.substr(5)));
    const nhtrack::Scenario sc = nhtrack::load_scenario_text(text, "fuzz.yaml", overrides);
    (void)nhtrack::scenario_to_yaml(sc);  // what `nhtrack run` writes next to the trace
  } catch (const nhtrack::InvalidInput&) {
  }
  return 0;
}
