// nhtrack identify's input and outputs: the log CSV, identified.json, identified.yaml.
#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../core/csv_line.hpp"
#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/sim/identify.hpp"

namespace nhtrack {
namespace {

constexpr std::size_t kMaxRows = 10000000;

using LogField = detail::CsvField;

std::vector<LogField> split_log_line(const std::string& line) { return detail::split_csv_line(line); }

[[noreturn]] void log_fail_at(const std::string& path, int line, int col, const std::string& field,
                          const std::string& value, const std::string& rule) {
  throw InvalidInput(field, value, rule, SourceLocation{path, line, col});
}

}  // namespace

IdentifyLog read_identify_log(const std::string& path, const IdentifyOptions& opt,
                              bool use_wheel_angles) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput("file", path, "cannot read file", SourceLocation{path, 0, 0});
  IdentifyLog log;
  log.source = path;
  std::string line;
  if (!std::getline(in, line))
    log_fail_at(path, 1, 1, "header", "(empty file)",
            "the first line must name the columns, e.g. t_s,v_m_per_s,w_rad_per_s,tau_right_n_m,"
            "tau_left_n_m");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<LogField> head = split_log_line(line);
  // t, tau_R, tau_L, v, w, phi_R, phi_L
  const std::array<std::string, 7> names = {"t_s",       "tau_right_n_m", "tau_left_n_m",
                                            "v_m_per_s", "w_rad_per_s",   "phi_right_rad",
                                            "phi_left_rad"};
  std::array<int, 7> index = {-1, -1, -1, -1, -1, -1, -1};
  for (std::size_t c = 0; c < head.size(); ++c)
    for (std::size_t k = 0; k < names.size(); ++k)
      if (head[c].text == names[k]) {
        if (index[k] >= 0) log_fail_at(path, 1, head[c].col, "header", head[c].text, "duplicate column");
        index[k] = static_cast<int>(c);
      }
  const std::string required =
      " (required: t_s, tau_right_n_m, tau_left_n_m, and v_m_per_s, w_rad_per_s or "
      "phi_right_rad, phi_left_rad; other columns are ignored)";
  for (std::size_t k = 0; k < 3; ++k)
    if (index[k] < 0) log_fail_at(path, 1, 1, "header", line, "has no column " + names[k] + required);
  const bool have_v = index[3] >= 0 && index[4] >= 0;
  const bool have_phi = index[5] >= 0 && index[6] >= 0;
  if (use_wheel_angles && !have_phi)
    log_fail_at(path, 1, 1, "header", line,
            std::string("has no column ") + (index[5] < 0 ? names[5] : names[6]) +
                " (identify.signals: wheel_angles needs phi_right_rad and phi_left_rad)");
  if (!have_v && !have_phi) {
    const std::size_t missing = index[3] >= 0 ? 4 : index[4] >= 0 ? 3 : index[5] >= 0 ? 6 : index[6] >= 0 ? 5 : 3;
    log_fail_at(path, 1, 1, "header", line, "has no column " + names[missing] + required);
  }
  log.wheel_angles = use_wheel_angles || !have_v;
  std::vector<std::size_t> use = {0, 1, 2};
  if (log.wheel_angles) use.insert(use.end(), {5, 6});
  else use.insert(use.end(), {3, 4});
  std::array<std::vector<double>, 7> col;
  int lineno = 1;
  int blank_from = 0;
  while (detail::next_csv_row(in, line, lineno, blank_from)) {
    if (blank_from) log_fail_at(path, blank_from, 1, "row", "(empty line)", "rows must not be empty");
    if (col[0].size() >= kMaxRows)
      log_fail_at(path, lineno, 1, "rows", "more than " + std::to_string(kMaxRows),
              "a log may have at most " + std::to_string(kMaxRows) + " rows");
    const std::vector<LogField> f = split_log_line(line);
    if (f.size() != head.size()) {
      const int c = f.size() > head.size() ? f[head.size()].col : static_cast<int>(line.size()) + 1;
      log_fail_at(path, lineno, c, "row", std::to_string(f.size()) + " fields",
              "must have " + std::to_string(head.size()) + " fields, like the header");
    }
    for (std::size_t k : use) {
      const LogField& fld = f[static_cast<std::size_t>(index[k])];
      double v = 0.0;
      const char* b = fld.text.data();
      const char* e = b + fld.text.size();
      if (b != e && *b == '+') ++b;
      const auto res = std::from_chars(b, e, v);
      if (fld.text.empty() || res.ec != std::errc() || res.ptr != e)
        log_fail_at(path, lineno, fld.col, names[k], fld.text.empty() ? "(empty)" : fld.text,
                "must be a number");
      if (!std::isfinite(v)) log_fail_at(path, lineno, fld.col, names[k], fld.text, "must be finite");
      if (k == 0 && !col[0].empty() && !(v > col[0].back()))
        log_fail_at(path, lineno, fld.col, names[k], fld.text,
                "must be greater than the previous row's " + format_number(col[0].back()) +
                    " (t strictly increasing)");
      col[k].push_back(v);
    }
  }
  log.t_s = std::move(col[0]);
  log.tau_right_n_m = std::move(col[1]);
  log.tau_left_n_m = std::move(col[2]);
  if (log.wheel_angles) {
    log.right = std::move(col[5]);
    log.left = std::move(col[6]);
  } else {
    opt.validate();  // r and R are needed for the wheel speeds
    const double r = opt.wheel_radius_m, rr = opt.half_track_m;
    log.right.resize(log.t_s.size());
    log.left.resize(log.t_s.size());
    for (std::size_t i = 0; i < log.t_s.size(); ++i) {
      log.right[i] = (col[3][i] + rr * col[4][i]) / r;
      log.left[i] = (col[3][i] - rr * col[4][i]) / r;
    }
  }
  return log;
}

std::string identified_json(const IdentifyResult& r) {
  using nlohmann::json;
  json j;
  for (std::size_t c = 0; c < 4; ++c)
    j[IdentifyResult::kNames[c]] = {{"value", r.params[c].value},
                                    {"sd", r.params[c].sd},
                                    {"sd_white", r.params[c].sd_white}};
  j["samples_used"] = r.samples_used;
  j["rows_used"] = r.rows_used;
  j["span_s"] = {r.t_first_s, r.t_last_s};
  j["signals"] = r.wheel_angles ? "wheel_angles" : "wheel_speeds";
  j["sample_step_s"] = r.sample_step_s;
  j["filter_time_constant_s"] = r.filter_time_constant_s;
  j["newey_west_lags"] = r.newey_west_lags;
  j["residual_rms_n_m"] = r.residual_rms_n_m;
  j["torque_rms_n_m"] = r.torque_rms_n_m;
  j["information_matrix"] = {{"normalisation", "Phi^T Phi / rows, columns scaled to unit RMS"},
                             {"min_eigenvalue", r.min_eigenvalue},
                             {"condition_number", r.condition_number}};
  j["excitation"] = {{"max_abs_dv_dt_m_per_s2", r.max_abs_dv_dt_m_per_s2},
                     {"max_abs_dw_dt_rad_per_s2", r.max_abs_dw_dt_rad_per_s2},
                     {"wheel_speed_range_rad_per_s",
                      {r.min_wheel_speed_rad_per_s, r.max_wheel_speed_rad_per_s}}};
  j["options"] = {{"wheel_radius_m", r.options.wheel_radius_m},
                  {"half_track_m", r.options.half_track_m},
                  {"sign_smoothing_rad_per_s", r.options.sign_smoothing_rad_per_s},
                  {"torque_held", r.options.torque_held},
                  {"torque_latency_s", r.options.torque_latency_s},
                  {"torque_lag_s", r.options.torque_lag_s},
                  {"max_relative_sd", r.options.max_relative_sd},
                  {"stiction_speed_rad_per_s", r.options.stiction_speed_rad_per_s}};
  return j.dump(2) + "\n";
}

std::string identified_yaml(const IdentifyResult& r) {
  const auto& p = r.params;
  auto num = [](double x) { return format_number(x); };
  std::ostringstream os;
  os << "# nhtrack identify: M = " << num(p[0].value) << " +/- " << num(p[0].sd) << " kg, I = "
     << num(p[1].value) << " +/- " << num(p[1].sd) << " kg m^2, c = " << num(p[2].value)
     << " +/- " << num(p[2].sd) << " N m, d = " << num(p[3].value) << " +/- " << num(p[3].sd)
     << " N m s (1 sd)\n"
     << "# from " << r.samples_used << " samples, t = " << num(r.t_first_s) << " to "
     << num(r.t_last_s) << " s; merge into the scenario's torque_controller, or as overrides:\n"
     << "#   --set torque_controller.bandwidth_rad_per_s=4"
     << " --set torque_controller.nominal_mass_kg=" << num(p[0].value)
     << " --set torque_controller.nominal_yaw_inertia_kg_m2=" << num(p[1].value)
     << " --set torque_controller.wheel_friction.enabled=true"
     << " --set 'torque_controller.theta_hat0=[" << num(p[0].value) << ", " << num(p[1].value)
     << ", " << num(p[2].value) << ", " << num(p[3].value) << "]'\n"
     << "# the nominals set K_p = bandwidth diag(M, I) (they are used only with a bandwidth;\n"
     << "# 4 rad/s as the parking built-ins; it replaces a kp, which must then go)\n"
     << "torque_controller:\n"
     << "  bandwidth_rad_per_s: 4\n"
     << "  nominal_mass_kg: " << num(p[0].value) << "\n"
     << "  nominal_yaw_inertia_kg_m2: " << num(p[1].value) << "\n"
     // the controller's own smoothing (of the commanded wheel speed), not the fit's
     << "  wheel_friction: {enabled: true, sign_smoothing_rad_per_s: "
     << num(WheelFrictionModel{}.sign_smoothing_rad_per_s) << "}\n"
     << "  theta_hat0: [" << num(p[0].value) << ", " << num(p[1].value) << ", " << num(p[2].value)
     << ", " << num(p[3].value) << "]\n";
  return os.str();
}

}  // namespace nhtrack
