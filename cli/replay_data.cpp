#include "replay_data.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "nhtrack/core/error.hpp"
#include "nhtrack/sim/simulator.hpp"

namespace fs = std::filesystem;

namespace nhtrack::cli {

void ReplayTrack::decimate(std::size_t k) {
  if (k <= 1 || size() < 3) return;
  const std::size_t n = size();
  for (std::vector<double>* c :
       {&t_s, &x_m, &y_m, &theta_rad, &x_r_m, &y_r_m, &theta_r_rad, &x_e_m, &y_e_m, &theta_e_rad,
        &tau_right_n_m, &tau_left_n_m, &m_hat_kg, &i_hat_kg_m2, &x_believed_m, &y_believed_m,
        &theta_believed_rad}) {
    if (c->empty()) continue;  // believed columns of a trace without them
    std::vector<double> d;
    d.reserve(n / k + 2);
    for (std::size_t i = 0; i < n; i += k) d.push_back((*c)[i]);
    if ((n - 1) % k != 0) d.push_back(c->back());
    *c = std::move(d);
  }
}

ReplayTrack read_trace_csv(const std::string& path, const std::string& name) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput("trace", name, "cannot be read");
  ReplayTrack tr;
  struct Col {
    const char* name;
    std::vector<double>* out;
    long index = -1;
    bool inf_ok = false;  // a standard deviation: +inf = not excited
  };
  std::vector<Col> cols = {{"t_s", &tr.t_s},
                {"x_m", &tr.x_m},
                {"y_m", &tr.y_m},
                {"theta_rad", &tr.theta_rad},
                {"x_r_m", &tr.x_r_m},
                {"y_r_m", &tr.y_r_m},
                {"theta_r_rad", &tr.theta_r_rad},
                {"x_e_m", &tr.x_e_m},
                {"y_e_m", &tr.y_e_m},
                {"theta_e_rad", &tr.theta_e_rad},
                {"tau_right_n_m", &tr.tau_right_n_m},
                {"tau_left_n_m", &tr.tau_left_n_m},
                {"M_hat_kg", &tr.m_hat_kg},
                {"I_hat_kg_m2", &tr.i_hat_kg_m2}};
  std::string line;
  if (!std::getline(in, line))
    throw InvalidInput("header", "(empty file)", "must list the trace columns (t_s,x_m,...)",
                       {name, 1, 1});
  {
    std::stringstream ss(line);
    std::string c;
    for (long i = 0; std::getline(ss, c, ','); ++i)
      for (Col& k : cols)
        if (c == k.name) k.index = i;
    for (const Col& k : cols)
      if (k.index < 0)
        throw InvalidInput(k.name, "(missing)", "trace.csv must have this column", {name, 1, 1});
    // the believed pose: optional, all three or none
    Col believed[] = {{"x_believed_m", &tr.x_believed_m},
                      {"y_believed_m", &tr.y_believed_m},
                      {"theta_believed_rad", &tr.theta_believed_rad}};
    std::stringstream hs(line);
    for (long i = 0; std::getline(hs, c, ','); ++i)
      for (Col& k : believed)
        if (c == k.name) k.index = i;
    const int nb = (believed[0].index >= 0) + (believed[1].index >= 0) + (believed[2].index >= 0);
    // the estimates' standard deviations: optional, both or none
    Col sd[] = {{"sd_M_hat_kg", &tr.sd_m_hat_kg, -1, true}, {"sd_I_hat_kg_m2", &tr.sd_i_hat_kg_m2, -1, true}};
    std::stringstream ss2(line);
    for (long i = 0; std::getline(ss2, c, ','); ++i)
      for (Col& k : sd)
        if (c == k.name) k.index = i;
    if ((sd[0].index >= 0) != (sd[1].index >= 0))
      throw InvalidInput(sd[0].index < 0 ? sd[0].name : sd[1].name, "(missing)",
                         "trace.csv has one of sd_M_hat_kg and sd_I_hat_kg_m2: it must have both", {name, 1, 1});
    if (sd[0].index >= 0) cols.insert(cols.end(), std::begin(sd), std::end(sd));
    if (nb == 3) cols.insert(cols.end(), std::begin(believed), std::end(believed));
    else if (nb > 0)
      for (const Col& k : believed)
        if (k.index < 0)
          throw InvalidInput(k.name, "(missing)",
                             "trace.csv has some believed-pose columns: it must have all three",
                             {name, 1, 1});
  }
  long max_index = 0;
  for (const Col& k : cols) max_index = std::max(max_index, k.index);
  std::vector<long> where(static_cast<std::size_t>(max_index) + 1, -1);  // column -> cols[]
  for (std::size_t j = 0; j < cols.size(); ++j) where[static_cast<std::size_t>(cols[j].index)] = static_cast<long>(j);
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::size_t start = 0;
    long field = 0;
    std::size_t found = 0;
    while (start <= line.size() && field <= max_index) {
      std::size_t end = line.find(',', start);
      if (end == std::string::npos) end = line.size();
      const long j = where[static_cast<std::size_t>(field)];
      if (j >= 0) {
        const char* b = line.data() + start;
        const char* e = line.data() + end;
        double v = 0.0;
        const auto r = std::from_chars(b, e, v);
        const SourceLocation loc{name, lineno, static_cast<int>(start) + 1};
        const std::string text(b, e);
        if (r.ec != std::errc() || r.ptr != e)
          throw InvalidInput(cols[static_cast<std::size_t>(j)].name, text.empty() ? "(empty)" : text, "must be a number", loc);
        const Col& col = cols[static_cast<std::size_t>(j)];
        if (col.inf_ok ? !(v >= 0.0) : !std::isfinite(v))
          throw InvalidInput(col.name, text, col.inf_ok ? "must be >= 0 (inf: not excited)" : "must be finite", loc);
        cols[static_cast<std::size_t>(j)].out->push_back(v);
        ++found;
      }
      if (end == line.size()) break;
      start = end + 1;
      ++field;
    }
    if (found != cols.size())
      throw InvalidInput("row", "(" + std::to_string(field + 1) + " fields)",
                         "must have the header's " + std::to_string(max_index + 1) +
                             " or more fields",
                         {name, lineno, 1});
    const std::size_t n = tr.t_s.size();
    if (n >= 2 && !(tr.t_s[n - 1] > tr.t_s[n - 2]))
      throw InvalidInput("t_s", format_number(tr.t_s[n - 1]), "must increase from row to row",
                         {name, lineno, static_cast<int>(1)});
  }
  if (tr.t_s.empty()) throw InvalidInput("trace", name, "has a header but no rows");
  return tr;
}

void read_summary_json(const std::string& text, const std::string& sname, ReplayRun& run) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw InvalidInput("summary", sname, std::string("is not valid JSON: ") + e.what());
  }
  // a dotted path into j, or InvalidInput naming it
  auto at = [&](const std::string& path) -> const nlohmann::json& {
    const nlohmann::json* p = &j;
    std::stringstream ss(path);
    std::string k;
    while (std::getline(ss, k, '.')) {
      if (!p->is_object() || !p->contains(k))
        throw InvalidInput(path, "(missing)",
                           "summary.json lacks it (written by an older nhtrack? run it again)",
                           {sname, 0, 0});
      p = &(*p)[k];
    }
    return *p;
  };
  auto num = [&](const std::string& path) {
    const auto& v = at(path);
    if (!v.is_number()) throw InvalidInput(path, v.dump(), "must be a number", {sname, 0, 0});
    return v.get<double>();
  };
  auto str = [&](const std::string& path) {
    const auto& v = at(path);
    if (!v.is_string()) throw InvalidInput(path, v.dump(), "must be a string", {sname, 0, 0});
    return v.get<std::string>();
  };
  auto positive = [&](const std::string& path) {
    const double v = num(path);
    if (!(v > 0) || !std::isfinite(v))
      throw InvalidInput(path, format_number(v), "must be finite and > 0", {sname, 0, 0});
    return v;
  };
  run.scenario = str("scenario");
  run.outcome = str("outcome");
  run.plant_type = str("plant.type");
  run.t_end_s = num("t_end");
  run.position_tolerance_m = num("convergence.position_tolerance_m");
  run.peak_abs_wheel_torque_n_m =
      std::max(num("peak_abs_wheel_torque.right"), num("peak_abs_wheel_torque.left"));
  run.obstacles.clear();
  run.min_clearance_m = std::numeric_limits<double>::quiet_NaN();
  if (j.contains("obstacles")) {
    const auto& o = j["obstacles"];
    auto bad = [&] {
      throw InvalidInput("obstacles", o.dump().substr(0, 80),
                         "must be a list of polygons, each at least 3 [x, y] points of finite numbers",
                         {sname, 0, 0});
    };
    if (!o.is_array()) bad();
    for (const auto& poly : o) {
      if (!poly.is_array() || poly.size() < 3) bad();
      std::vector<std::array<double, 2>> pts;
      for (const auto& pt : poly) {
        if (!pt.is_array() || pt.size() != 2 || !pt[0].is_number() || !pt[1].is_number()) bad();
        const std::array<double, 2> q{pt[0].get<double>(), pt[1].get<double>()};
        if (!std::isfinite(q[0]) || !std::isfinite(q[1])) bad();
        pts.push_back(q);
      }
      run.obstacles.push_back(std::move(pts));
    }
    const auto& c = at("min_clearance_m");
    if (c.is_number()) run.min_clearance_m = c.get<double>();
  }
  run.true_mass_kg = num("plant.effective_mass_kg");
  run.true_inertia_kg_m2 = num("plant.effective_yaw_inertia_kg_m2");
  run.wheel_radius_m = positive("plant.wheel_radius_m");
  run.half_track_m = positive("plant.half_track_m");
  // the terminal's line, from the library
  Summary s;
  s.scenario = run.scenario;
  if (run.outcome == "converged") s.outcome = Outcome::kConverged;
  else if (run.outcome == "not_converged") s.outcome = Outcome::kNotConverged;
  else if (run.outcome == "diverged") s.outcome = Outcome::kDiverged;
  else if (run.outcome == "collided") s.outcome = Outcome::kCollided;
  else
    throw InvalidInput("outcome", run.outcome, "must be converged, not_converged, diverged or collided",
                       {sname, 0, 0});
  s.message = str("message");
  s.t_end = run.t_end_s;
  s.final_error.theta_e = num("final_error.theta_e");
  s.convergence.final_position_error_m = num("convergence.final_position_error_m");
  run.outcome_line = outcome_line(s);
  run.warnings.clear();
  const auto& w = at("warnings");
  if (!w.is_array()) throw InvalidInput("warnings", w.dump(), "must be an array", {sname, 0, 0});
  for (const auto& x : w) {
    if (!x.is_object() || !x.contains("code") || !x["code"].is_string() || !x.contains("message") ||
        !x["message"].is_string())
      throw InvalidInput("warnings", x.dump(), "each must be {code, message} strings", {sname, 0, 0});
    run.warnings.push_back(x["code"].get<std::string>() + ": " + x["message"].get<std::string>());
  }
}

ReplayRun load_run_dir(const std::string& dir, const std::string& field) {
  const fs::path d(dir);
  std::error_code ec;
  if (!fs::is_directory(d, ec)) throw InvalidInput(field, dir, "is not a directory");
  const std::string tc = (d / "trace.csv").string(), sj = (d / "summary.json").string();
  if (!fs::exists(tc, ec))
    throw InvalidInput(field, dir,
                       "has no trace.csv (is it a finished run directory? `nhtrack run SCENARIO "
                       "--out DIR` makes one)");
  std::ifstream in(sj, std::ios::binary);
  if (!in) throw InvalidInput(field, dir, "has no summary.json (is it a finished run directory?)");
  std::stringstream b;
  b << in.rdbuf();
  ReplayRun run;
  run.label = d.lexically_normal().filename().string();
  if (run.label.empty() || run.label == ".") run.label = fs::absolute(d, ec).lexically_normal().filename().string();
  if (run.label.empty()) run.label = dir;
  read_summary_json(b.str(), sj, run);
  run.track = read_trace_csv(tc, tc);
  const std::string ti = (d / "trace_ideal.csv").string();
  if (run.plant_type == "mujoco" && fs::exists(ti, ec)) run.ideal = read_trace_csv(ti, ti);
  return run;
}

std::size_t replay_stride(const std::vector<const ReplayTrack*>& tracks, std::size_t max_rows) {
  std::size_t total = 0;
  for (const auto* t : tracks) total += t->size();
  if (max_rows == 0 || total <= max_rows) return 1;
  return (total + max_rows - 1) / max_rows;
}

}  // namespace nhtrack::cli
