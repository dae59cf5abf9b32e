// nhtrack identify RUN_DIR_OR_CSV [--set KEY=VALUE]... [--out DIR]: a thin layer over
// nhtrack/sim/identify.hpp. The geometry comes from the run directory's summary.json (plant.*)
// unless --set gives it; the outputs are written together or not at all (AtomicFileSet).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/output.hpp"
#include "nhtrack/sim/identify.hpp"

namespace nhtrack::cli {
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kKeys = {
    "robot.wheel_radius_m",           "robot.half_track_m",
    "identify.filter_time_constant_s", "identify.sign_smoothing_rad_per_s",
    "identify.torque_latency_s",       "identify.torque_lag_s",
    "identify.torque_held",            "identify.max_relative_sd",
    "identify.signals",                "identify.stiction_speed_rad_per_s"};

}  // namespace

int cmd_identify(const IdentifyArgs& a) {
  std::error_code ec;
  const bool is_dir = fs::is_directory(a.input, ec);
  const std::string csv = is_dir ? (fs::path(a.input) / "trace.csv").string() : a.input;
  if (!fs::exists(csv, ec))
    throw InvalidInput("RUN_DIR_OR_CSV", a.input,
                       is_dir ? "is a directory without trace.csv" : "no such file or directory");
  IdentifyOptions opt;
  // a run directory's geometry
  const fs::path summary = fs::path(csv).parent_path() / "summary.json";
  if (fs::is_regular_file(summary, ec)) {
    std::ifstream in(summary);
    const auto j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("plant") && j["plant"].is_object()) {
      const auto& p = j["plant"];
      if (p.contains("wheel_radius_m") && p["wheel_radius_m"].is_number())
        opt.wheel_radius_m = p["wheel_radius_m"].get<double>();
      if (p.contains("half_track_m") && p["half_track_m"].is_number())
        opt.half_track_m = p["half_track_m"].get<double>();
    }
  }
  bool angles = false;
  for (const std::string& s : a.sets) {
    const SourceLocation where{"--set " + s, 0, 0};
    const std::size_t eq = s.find('=');
    if (eq == std::string::npos)
      throw InvalidInput("--set", s, "must be KEY=VALUE", {});
    const std::string key = s.substr(0, eq), value = s.substr(eq + 1);
    if (std::find(kKeys.begin(), kKeys.end(), key) == kKeys.end()) {
      const std::string near = nearest(key, kKeys);
      std::string rule = "unknown key for identify";
      rule += near.empty() ? " (the keys: robot.wheel_radius_m, robot.half_track_m, identify.*)"
                           : " (did you mean '" + near + "'?)";
      throw InvalidInput(key, value, rule, where);
    }
    if (key == "identify.signals") {
      if (value != "wheel_speeds" && value != "wheel_angles")
        throw InvalidInput(key, value, "must be wheel_speeds or wheel_angles", where);
      angles = value == "wheel_angles";
      continue;
    }
    if (key == "identify.torque_held") {
      if (value != "true" && value != "false")
        throw InvalidInput(key, value, "must be true or false", where);
      opt.torque_held = value == "true";
      continue;
    }
    double v = 0.0;
    const char* b = value.data();
    const char* e = b + value.size();
    const auto res = std::from_chars(b, e, v);
    if (value.empty() || res.ec != std::errc() || res.ptr != e || !std::isfinite(v))
      throw InvalidInput(key, value, "must be a finite number", where);
    if (key == "robot.wheel_radius_m") opt.wheel_radius_m = v;
    else if (key == "robot.half_track_m") opt.half_track_m = v;
    else if (key == "identify.filter_time_constant_s") opt.filter_time_constant_s = v;
    else if (key == "identify.sign_smoothing_rad_per_s") opt.sign_smoothing_rad_per_s = v;
    else if (key == "identify.torque_latency_s") opt.torque_latency_s = v;
    else if (key == "identify.torque_lag_s") opt.torque_lag_s = v;
    else if (key == "identify.stiction_speed_rad_per_s") opt.stiction_speed_rad_per_s = v;
    else opt.max_relative_sd = v;
  }
  opt.validate();
  const std::string out =
      a.out.empty() ? (fs::path(csv).parent_path().empty() ? std::string(".")
                                                           : fs::path(csv).parent_path().string())
                    : a.out;
  AtomicFileSet files(out);  // checks the directory before any work
  const IdentifyLog log = read_identify_log(csv, opt, angles);
  const IdentifyResult r = identify(log, opt);
  files.write("identified.json", identified_json(r));
  files.write("identified.yaml", identified_yaml(r));
  files.commit();
  const std::array<const char*, 4> units = {"kg", "kg m^2", "N m", "N m s"};
  std::cout << "identify: " << r.samples_used << " samples (" << (r.wheel_angles ? "wheel angles" : "wheel speeds")
            << "), t = " << fmt(r.t_first_s, 6) << " to " << fmt(r.t_last_s, 6)
            << " s, filter time constant " << fmt(r.filter_time_constant_s) << " s\n";
  for (std::size_t c = 0; c < 4; ++c)
    std::cout << "  " << IdentifyResult::kNames[c] << " = " << fmt(r.params[c].value, 6) << " +/- "
              << fmt(r.params[c].sd, 3) << " " << units[c] << "\n";
  std::cout << "  information matrix (normalised): smallest eigenvalue " << fmt(r.min_eigenvalue, 3)
            << ", condition number " << fmt(r.condition_number, 3) << "\n"
            << "  wrote " << out << "/{identified.json, identified.yaml}\n";
  return kExitOk;
}

}  // namespace nhtrack::cli
