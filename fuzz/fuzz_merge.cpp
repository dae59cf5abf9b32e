// libFuzzer target: `nhtrack merge`'s readers (each shard's sweep.json and runs.csv) and its
// checks. The input holds one or more shards, each "sweep.json text", a line "%%", "runs.csv
// text", separated by a line "%%%%"; they are written to directories and merged. Bad input must
// end as InvalidInput; any other exception, a crash or a sanitizer report is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "nhtrack/core/error.hpp"
#include "nhtrack/sim/sweep.hpp"

namespace {

std::vector<std::string> split(const std::string& text, const std::string& sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t at = text.find(sep, start);
    out.push_back(text.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return out;
    start = at + sep.size();
  }
}

void write(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  static const fs::path root = fs::temp_directory_path() / ("nhtrack_fuzz_merge_" + std::to_string(getpid()));
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto shards = split(text, "\n%%%%\n");
  if (shards.size() > 8) return 0;  // a handful of shards is enough to reach every check
  std::vector<std::string> dirs;
  fs::remove_all(root);
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const fs::path d = root / std::to_string(i);
    fs::create_directories(d);
    const auto parts = split(shards[i], "\n%%\n");
    write((d / "sweep.json").string(), parts[0]);
    if (parts.size() > 1) write((d / "runs.csv").string(), parts[1]);
    dirs.push_back(d.string());
  }
  try {
    std::string runs_csv, sweep_json;
    nhtrack::merge_sweeps(dirs, runs_csv, sweep_json);
  } catch (const nhtrack::InvalidInput&) {
  }
  return 0;
}
