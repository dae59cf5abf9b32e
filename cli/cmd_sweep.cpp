// nhtrack sweep | merge
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "common.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/output.hpp"
#include "nhtrack/sim/sweep.hpp"
#include "figures.hpp"
#include "sweep_report.hpp"

namespace nhtrack::cli {
namespace {

// K/M, digits only (no sign, space or exponent), 1 <= K <= M; M <= N is checked by the library
void parse_shard(const std::string& shard, SweepOptions& opt) {
  const auto slash = shard.find('/');
  auto whole = [](const std::string& t, int& v) {
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos) return false;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    return r.ec == std::errc() && r.ptr == t.data() + t.size();
  };
  int k = 0, m = 0;
  if (slash == std::string::npos || !whole(shard.substr(0, slash), k) ||
      !whole(shard.substr(slash + 1), m) || m < 1 || k < 1 || k > m)
    throw InvalidInput("--shard", shard, "must be K/M with 1 <= K <= M (e.g. 2/8)");
  opt.shard_index = k;
  opt.shard_count = m;
}

// "final position error [m]: p50 ..., p90 ..., p99 ..., max ...; N converged, ..."
std::string percentile_line(const std::string& sweep_json_text) {
  const auto j = nlohmann::json::parse(sweep_json_text);
  std::string l;
  const auto& pc = j["percentiles"]["final_position_error_m"];
  if (j["ok_runs"].get<long>() > 0)
    l = "final position error [m]: p50 " + fmt(pc["p50"].get<double>(), 3) + ", p90 " +
        fmt(pc["p90"].get<double>(), 3) + ", p99 " + fmt(pc["p99"].get<double>(), 3) + ", max " +
        fmt(pc["max"].get<double>(), 3) + "; ";
  const auto& oc = j["outcomes"];
  return l + std::to_string(oc["converged"].get<long>()) + " converged, " +
         std::to_string(oc["not_converged"].get<long>()) + " not converged, " +
         (oc.value("collided", 0L) > 0 ? std::to_string(oc["collided"].get<long>()) + " collided, "
                                       : std::string()) +
         std::to_string(oc["diverged"].get<long>()) + " diverged, " +
         std::to_string(oc["invalid_input"].get<long>()) + " rejected as bad input";
}

}  // namespace

int cmd_sweep(const SweepArgs& a) {
  const Scenario base = load_with_plant(a.scenario, a.sets, a.plant);
  SweepPlan plan = plan_sweep(base, a.vary, a.runs,
                              a.seed_given ? std::optional<std::uint64_t>(a.seed) : std::nullopt,
                              a.threads);
  const std::vector<VarySpec>& specs = plan.specs;
  SweepOptions& opt = plan.options;
  parse_shard(a.shard, opt);
  // M <= N and the shard's size, before anything runs or is written
  const std::size_t n_runs = sweep_shard_runs(opt);
  for (const auto& w : plan.warnings) std::cerr << "nhtrack: warning: " << w << "\n";
  const std::string out = a.out.empty() ? "out/sweep-" + base.name : a.out;
  AtomicFileSet files(out);
  const bool tty = ::isatty(2) != 0;
  long last_shown = -1;
  auto progress = [&](long done, long total) {
    const int width = 40;
    const int fill = total > 0 ? static_cast<int>(width * done / total) : width;
    if (!tty && done != total && done - last_shown < std::max(1L, total / 10)) return;
    last_shown = done;
    std::fprintf(stderr, "%s[%s%s] %ld/%ld runs%s", tty ? "\r" : "", std::string(fill, '=').c_str(),
                 std::string(width - fill, ' ').c_str(), done, total, tty ? "" : "\n");
    std::fflush(stderr);
  };
  // runs.csv is written as the rows come, in run order; sweep.json and the report keep only
  // what they need of each row (SweepStats, SweepDigest)
  const bool out_existed = std::filesystem::exists(out);
  SweepStats stats;
  stats.reserve(n_runs);
  SweepDigest digest(specs.size(), n_runs);
  SweepTiming timing;
  {
    const std::string csv_path = files.temp_path("runs.csv");
    std::ofstream csv(csv_path, std::ios::binary | std::ios::trunc);
    try {
      csv << sweep_runs_csv_header(specs);
      timing = run_sweep_streamed(base, specs, opt, [&](SweepRow&& row) {
        csv << sweep_runs_csv_line(row);
        if (!csv) throw InvalidInput("--out", out, "cannot write runs.csv");
        stats.add(row);
        digest.add(row);
      }, progress);
      csv.close();
      if (!csv) throw InvalidInput("--out", out, "cannot write runs.csv");
    } catch (...) {
      // nothing written: the staged file goes with `files`, the directory if this made it
      csv.close();
      std::error_code ec;
      std::filesystem::remove(csv_path, ec);
      if (!out_existed) std::filesystem::remove(out, ec);  // only when empty
      throw;
    }
  }
  if (tty) std::fprintf(stderr, "\n");
  const std::string sj = stats.json(base, specs, opt, timing);
  files.write("sweep.json", sj);
  // sweep.png and report.html
  SweepReportInput ri;
  ri.scenario_arg = a.scenario;
  ri.sets = a.sets;
  ri.plant = a.plant;
  ri.specs = &specs;
  ri.digest = &digest;
  ri.sweep_json = sj;
  ri.position_tolerance_m = base.goal.position_tolerance_m;
  ri.heading_tolerance_rad = base.goal.heading_tolerance_rad;
  ri.window_s = base.goal.window_s;
  ri.command = "nhtrack sweep " + a.scenario + " --runs " + std::to_string(opt.runs) +
               (a.seed_given ? " --seed " + std::to_string(a.seed) : std::string());
  for (const auto& v : a.vary) ri.command += " --vary '" + v + "'";
  for (const auto& v : a.sets) ri.command += " --set '" + v + "'";
  if (!a.plant.empty()) ri.command += " --plant " + a.plant;
  if (a.shard != "1/1") ri.command += " --shard " + a.shard;
  std::string png_note, png_bytes;
  if (find_gnuplot().empty()) {
    png_note = "sweep.png skipped: gnuplot not found on PATH (install it with `apt-get install gnuplot-nox`)";
  } else {
    const std::string png = files.temp_path("sweep.png");
    const std::string err = render_sweep_png(ri, png);
    if (!err.empty()) {
      std::cerr << "nhtrack: warning: sweep.png failed: " << err << "\n";
      png_note = "sweep.png failed (see the terminal)";
      std::remove(png.c_str());
    } else {
      std::ifstream in(png, std::ios::binary);
      std::stringstream b;
      b << in.rdbuf();
      png_bytes = b.str();
    }
  }
  if (!png_note.empty()) files.remove_on_commit("sweep.png");
  files.write("report.html", sweep_report_html(ri, png_bytes, png_note));
  files.commit();
  const long n_rows = digest.rows;
  // the outcomes first (the percentile line): "0 failed" next to 0 converged read as a success;
  // the count of runs that ended early (status not ok) is named for what it is
  std::cout << "sweep " << base.name << ": " << n_rows << " runs (shard " << a.shard << "), "
            << digest.failed << " ended early (diverged, step limit or bad input), "
            << fmt(timing.wall_time_s, 4) << " s on " << timing.threads
            << " threads, " << fmt(static_cast<double>(n_rows) / timing.wall_time_s, 4)
            << " runs/s\n  " << percentile_line(sj) << "\n  wrote " << out
            << "/{runs.csv, sweep.json, " << (png_note.empty() ? "sweep.png, " : "") << "report.html}\n";
  if (!png_note.empty()) std::cout << "  " << png_note << "\n";
  if (digest.invalid > 0) {
    std::string seeds;
    for (std::size_t i = 0; i < digest.first_invalid.size(); ++i)
      seeds += (i ? ", " : "") + std::to_string(digest.first_invalid[i].first) + " (seed " +
               std::to_string(digest.first_invalid[i].second) + ")";
    if (digest.invalid > 10) seeds += ", ...";
    std::cerr << "nhtrack: sweep: " << digest.invalid << " of " << n_rows
              << " runs were rejected as bad input: runs " << seeds << "; the first: "
              << digest.first_invalid_message << "\n";
    return kExitBadInput;
  }
  if (!a.strict) return kExitOk;
  if (digest.any_diverged) return kExitDiverged;
  if (digest.any_collided) return kExitCollided;
  if (digest.any_not_converged) return kExitNotConverged;
  if (digest.any_warning) return kExitWarning;
  return kExitOk;
}

int cmd_merge(const std::vector<std::string>& dirs, const std::string& out) {
  // the merge must not overwrite one of its shards
  std::error_code ec;
  for (const auto& d : dirs)
    if (std::filesystem::equivalent(d, out, ec))
      throw InvalidInput("--out", out, "is the shard directory " + d + "; merge into another directory");
  std::string csv, js;
  merge_sweeps(dirs, csv, js);
  AtomicFileSet files(out);
  files.write("runs.csv", csv);
  files.write("sweep.json", js);
  files.commit();
  std::cout << "merged " << dirs.size() << " shard(s) into " << out << "/{runs.csv, sweep.json}\n  "
            << percentile_line(js) << "\n";
  return kExitOk;
}

}  // namespace nhtrack::cli
