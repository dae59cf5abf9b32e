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
  sweep_shard_runs(opt);  // M <= N and the shard's size, before anything runs or is written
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
  const SweepResult r = run_sweep(base, specs, opt, progress);
  if (tty) std::fprintf(stderr, "\n");
  files.write("runs.csv", sweep_runs_csv(specs, r.rows));
  const std::string sj = sweep_json(base, specs, opt, r);
  files.write("sweep.json", sj);
  // sweep.png and report.html
  SweepReportInput ri;
  ri.scenario_arg = a.scenario;
  ri.sets = a.sets;
  ri.plant = a.plant;
  ri.specs = &specs;
  ri.result = &r;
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
  long failed = 0;
  std::vector<const SweepRow*> invalid;
  bool any_diverged = false, any_not_converged = false, any_warning = false, any_collided = false;
  for (const auto& row : r.rows) {
    failed += row.status != "ok";
    if (row.status == "invalid_input") invalid.push_back(&row);
    any_diverged |= row.outcome == "diverged";
    any_not_converged |= row.outcome == "not_converged";
    any_collided |= row.outcome == "collided";
    any_warning |= !row.warnings.empty();
  }
  std::cout << "sweep " << base.name << ": " << r.rows.size() << " runs (shard " << a.shard << "), "
            << failed << " failed, " << fmt(r.wall_time_s, 4) << " s on " << r.threads
            << " threads, " << fmt(static_cast<double>(r.rows.size()) / r.wall_time_s, 4)
            << " runs/s\n  " << percentile_line(sj) << "\n  wrote " << out
            << "/{runs.csv, sweep.json, " << (png_note.empty() ? "sweep.png, " : "") << "report.html}\n";
  if (!png_note.empty()) std::cout << "  " << png_note << "\n";
  if (!invalid.empty()) {
    std::string seeds;
    for (std::size_t i = 0; i < invalid.size() && i < 10; ++i)
      seeds += (i ? ", " : "") + std::to_string(invalid[i]->run) + " (seed " +
               std::to_string(invalid[i]->seed) + ")";
    if (invalid.size() > 10) seeds += ", ...";
    std::cerr << "nhtrack: sweep: " << invalid.size() << " of " << r.rows.size()
              << " runs were rejected as bad input: runs " << seeds << "; the first: "
              << invalid.front()->message << "\n";
    return kExitBadInput;
  }
  if (!a.strict) return kExitOk;
  if (any_diverged) return kExitDiverged;
  if (any_collided) return kExitCollided;
  if (any_not_converged) return kExitNotConverged;
  if (any_warning) return kExitWarning;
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
