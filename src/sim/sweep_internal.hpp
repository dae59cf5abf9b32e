// What sweep.cpp (one sweep's sweep.json) and sweep_merge.cpp (the merged one) share, so that
// both build sweep.json the same way.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace nhtrack {

struct SweepFailure {
  long run;
  std::uint64_t seed;
  std::string status, message;
};

// sweep.json's statistics: run counts by outcome, percentiles of each metric column (the ok
// runs' values in sweep_metric_names() order) and the failures with their seeds.
nlohmann::json sweep_stats_json(const std::vector<std::vector<double>>& columns, long total,
                                const std::vector<SweepFailure>& failures,
                                const std::map<std::string, long>& outcomes);
// sweep.json's header: scenario, seed, runs_requested, vary (the KEY=DIST texts).
nlohmann::json sweep_header_json(const std::string& scenario, std::uint64_t seed, long runs,
                                 const std::vector<std::string>& varies);

}  // namespace nhtrack
