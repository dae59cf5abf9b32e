#include "replay_html.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "footprint.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/output.hpp"

namespace nhtrack::cli {
namespace {

const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

// JSON that is safe inside <script>: no "</script>" or "<!--" can appear
std::string script_safe(const std::string& json) {
  std::string o;
  o.reserve(json.size());
  for (char c : json) {
    if (c == '<') o += "\\u003c";
    else o += c;
  }
  return o;
}

void put_array(std::string& out, const char* key, const std::vector<double>& v, int prec) {
  out += '"';
  out += key;
  out += "\":[";
  char buf[40];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v[i]);
    if (i) out += ',';
    out += buf;
  }
  out += ']';
}

// columns of one track; the reference pose only where it is drawn, the believed pose when read
std::string track_json(const ReplayTrack& t, bool with_reference) {
  std::string o = "{";
  put_array(o, "t", t.t_s, 6);
  o += ',';
  put_array(o, "x", t.x_m, 6);
  o += ',';
  put_array(o, "y", t.y_m, 6);
  o += ',';
  put_array(o, "th", t.theta_rad, 5);
  if (with_reference) {
    o += ',';
    put_array(o, "xr", t.x_r_m, 6);
    o += ',';
    put_array(o, "yr", t.y_r_m, 6);
    o += ',';
    put_array(o, "thr", t.theta_r_rad, 5);
  }
  const std::pair<const char*, const std::vector<double>*> rest[] = {
      {"xe", &t.x_e_m},          {"ye", &t.y_e_m},         {"the", &t.theta_e_rad},
      {"tr", &t.tau_right_n_m}, {"tl", &t.tau_left_n_m}, {"M", &t.m_hat_kg},
      {"I", &t.i_hat_kg_m2}};
  for (const auto& [k, v] : rest) {
    o += ',';
    put_array(o, k, *v, 5);
  }
  if (!t.sd_m_hat_kg.empty()) {  // the estimates' sd, -1 where not excited (+inf in the trace)
    for (const auto& [k, v] : {std::pair{"sM", &t.sd_m_hat_kg}, std::pair{"sI", &t.sd_i_hat_kg_m2}}) {
      std::vector<double> w(*v);
      for (double& x : w)
        if (!std::isfinite(x)) x = -1.0;
      o += ',';
      put_array(o, k, w, 4);
    }
  }
  if (t.has_believed()) {  // the pose the controller read: the "believed" ghost
    o += ',';
    put_array(o, "xb", t.x_believed_m, 6);
    o += ',';
    put_array(o, "yb", t.y_believed_m, 6);
    o += ',';
    put_array(o, "thb", t.theta_believed_rad, 5);
  }
  return o + "}";
}

nlohmann::json polygon_json(const Polygon& p) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& q : p) a.push_back({q[0], q[1]});
  return a;
}

std::string grid_words(double dt_s, std::size_t k) {
  return fmt(dt_s * 1e3 * static_cast<double>(k), 4) + " ms";
}

}  // namespace

const char* replay_colour(std::size_t i) { return kColours[i % std::size(kColours)]; }

std::string replay_html(std::vector<ReplayRun> runs, ReplayKind kind, const std::string& title) {
  if (kind == ReplayKind::kCompare)
    for (auto& r : runs) r.ideal = ReplayTrack{};  // compare shows each run's own robot
  std::vector<const ReplayTrack*> all;
  for (const auto& r : runs) {
    all.push_back(&r.track);
    if (r.ideal.size()) all.push_back(&r.ideal);
  }
  std::size_t total = 0;
  for (const auto* t : all) total += t->size();
  const std::size_t k = replay_stride(all, kReplayMaxRows);
  const double dt = runs.front().track.size() > 1 ? runs.front().track.t_s[1] - runs.front().track.t_s[0] : 0.0;
  std::string note;
  if (k > 1) {
    for (auto& r : runs) {
      r.track.decimate(k);
      r.ideal.decimate(k);
    }
    std::size_t kept = 0;
    for (const auto* t : all) kept += t->size();
    const char* th = k % 10 == 2 && k % 100 != 12 ? "nd" : k % 10 == 3 && k % 100 != 13 ? "rd" : "th";
    note = "Decimated for the page: every " + std::to_string(k) + th + " row of the trace (" +
           grid_words(dt, 1) + " grid, shown at " + grid_words(dt, k) + "), " +
           std::to_string(kept) + " of " + std::to_string(total) +
           " rows, to keep the page small; trace.csv has them all.";
  } else {
    note = "All " + std::to_string(total) + " rows of the trace" + (all.size() > 1 ? "s" : "") +
           (dt > 0 ? " (" + grid_words(dt, 1) + " grid)" : std::string()) + ".";
  }
  nlohmann::json meta;
  meta["kind"] = kind == ReplayKind::kRun ? "run" : "compare";
  meta["title"] = title;
  meta["note"] = note;
  nlohmann::json rm = nlohmann::json::array();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const ReplayRun& r = runs[i];
    const Footprint f = footprint(r.wheel_radius_m, r.half_track_m);
    rm.push_back({{"label", r.label},
                  {"colour", replay_colour(i)},
                  {"scenario", r.scenario},
                  {"outcome", r.outcome},
                  {"outcome_line", r.outcome_line},
                  {"warnings", r.warnings},
                  {"plant", r.plant_type},
                  {"tol", r.position_tolerance_m},
                  {"peak", r.peak_abs_wheel_torque_n_m},
                  {"obstacles", r.obstacles},
                  {"clearance", r.obstacles.empty() ? nlohmann::json(nullptr)
                                                    : nlohmann::json(r.min_clearance_m)},
                  {"M", r.true_mass_kg},
                  {"I", r.true_inertia_kg_m2},
                  {"radius", footprint_radius(r.wheel_radius_m, r.half_track_m)},
                  {"R", r.half_track_m},
                  {"footprint",
                   {{"chassis", polygon_json(f.chassis)},
                    {"wheels", {polygon_json(f.wheel_left), polygon_json(f.wheel_right)}},
                    {"nose", polygon_json(f.nose)}}}});
  }
  meta["runs"] = rm;
  std::string data = "{\"meta\":" + script_safe(meta.dump()) + ",\"tracks\":[";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (i) data += ',';
    data += "{\"robot\":" + track_json(runs[i].track, i == 0) + ",\"ideal\":" +
            (runs[i].ideal.size() ? track_json(runs[i].ideal, false) : std::string("null")) + "}";
  }
  data += "]}";
  std::string esc_title;
  for (char c : title) {
    if (c == '<') esc_title += "&lt;";
    else if (c == '&') esc_title += "&amp;";
    else esc_title += c;
  }
  std::string html;
  html.reserve(data.size() + 40000);
  html += "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>";
  html += esc_title;
  html += "</title>\n<style>\n";
  html += kReplayCss;
  html +=
      "</style></head>\n<body>\n"
      "<header><h1 id=\"title\"></h1><div id=\"outcomes\"></div><p id=\"note\"></p>"
      "<p id=\"error\" hidden></p></header>\n"
      "<div id=\"controls\"><button id=\"play\" type=\"button\">play</button>\n"
      "<label>speed <select id=\"speed\"><option value=\"0.25\">0.25×</option>"
      "<option value=\"0.5\">0.5×</option><option value=\"1\" selected>1×</option>"
      "<option value=\"2\">2×</option><option value=\"4\">4×</option>"
      "<option value=\"8\">8×</option></select></label>\n"
      "<input id=\"time\" type=\"range\" min=\"0\" max=\"1\" step=\"any\" value=\"0\" "
      "aria-label=\"time\">\n<span id=\"clock\"></span></div>\n"
      "<div id=\"main\"><figure><canvas id=\"view\" width=\"780\" height=\"520\"></canvas>"
      "<figcaption id=\"view-caption\"></figcaption></figure>\n"
      "<div id=\"side\"><figure><canvas id=\"closeup\" width=\"440\" height=\"300\"></canvas>"
      "<figcaption id=\"closeup-caption\"></figcaption></figure>\n"
      "<div id=\"legend\"></div><table id=\"readout\"></table></div></div>\n"
      "<div id=\"panels\">"
      "<canvas class=\"panel\" id=\"panel-position\" width=\"300\" height=\"210\"></canvas>"
      "<canvas class=\"panel\" id=\"panel-heading\" width=\"300\" height=\"210\"></canvas>"
      "<canvas class=\"panel\" id=\"panel-torque\" width=\"300\" height=\"210\"></canvas>"
      "<canvas class=\"panel\" id=\"panel-estimates\" width=\"300\" height=\"210\"></canvas>"
      "</div>\n<ul id=\"warnings\"></ul>\n"
      "<script type=\"application/json\" id=\"replay-data\">";
  html += data;
  html += "</script>\n<script>\n";
  html += kReplayJs;
  html += "</script>\n</body></html>\n";
  return html;
}

int cmd_replay(const std::string& run_dir, const std::string& out) {
  namespace fs = std::filesystem;
  const fs::path file = out.empty() ? fs::path(run_dir) / "replay.html" : fs::path(out);
  if (file.extension() != ".html") throw InvalidInput("--out", out, "must end in .html");
  ReplayRun run = load_run_dir(run_dir, "RUN_DIR");
  const std::string title =
      run.scenario + (run.ideal.size() ? " on MuJoCo, with the ideal model as a ghost" : "");
  AtomicFileSet files(file.has_parent_path() ? file.parent_path().string() : ".");
  files.write(file.filename().string(), replay_html({std::move(run)}, ReplayKind::kRun, title));
  files.commit();
  std::cout << "replay: " << file.string() << "\n";
  return 0;
}

}  // namespace nhtrack::cli
