#include "nhtrack/io/output.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "nhtrack/core/error.hpp"

namespace nhtrack {
namespace fs = std::filesystem;

std::string trace_csv_header(int np, bool wheel_friction, int q) {
  std::string h =
      "t_s,x_m,y_m,theta_rad,x_r_m,y_r_m,theta_r_rad,v_r_m_per_s,w_r_rad_per_s,"
      "x_e_m,y_e_m,theta_e_rad,v_m_per_s,w_rad_per_s,v_star_m_per_s,w_star_rad_per_s,"
      "tau_bar_1_n,tau_bar_2_n_m,tau_right_n_m,tau_left_n_m,"
      "M_hat_kg,I_hat_kg_m2";
  if (np == 4) h += wheel_friction ? ",c_hat_n_m,d_hat_n_m_s" : ",b_v_hat_n_s_per_m,b_w_hat_n_m_s";
  h += ",tau_m_hat_0,tau_m_hat_1,tau_m_hat_2";
  if (q > 3) h += ",tau_m_hat_3";
  h += ",tau_d_1_n,tau_d_2_n_m,saturated\n";
  return h;
}

void trace_row_values(const TraceRow& r, int np, double* out, int q) {
  double* o = out;
  for (double v : {r.t, r.pose.x, r.pose.y, r.pose.theta, r.ref.x, r.ref.y, r.ref.theta, r.ref.v,
                   r.ref.w, r.error.x_e, r.error.y_e, wrap_angle(r.error.theta_e), r.x2.v, r.x2.w,
                   r.cmd.v, r.cmd.w, r.tau_bar(0), r.tau_bar(1), r.wheels.right_n_m,
                   r.wheels.left_n_m})
    *o++ = v;
  for (int i = 0; i < np; ++i) *o++ = r.theta_hat(i);
  for (int i = 0; i < (q > 3 ? 4 : 3); ++i) *o++ = r.tau_m_hat(i);
  *o++ = r.tau_d(0);
  *o++ = r.tau_d(1);
  *o = r.saturated ? 1.0 : 0.0;
}

void write_trace_csv(std::ostream& os, const Trace& rows, int np, bool with_believed,
                     bool wheel_friction, int q, bool with_sd) {
  std::string out = trace_csv_header(np, wheel_friction, q);
  if (with_believed) {
    out.pop_back();
    out += ",x_believed_m,y_believed_m,theta_believed_rad\n";
  }
  if (with_sd) {
    out.pop_back();
    out += ",sd_M_hat_kg,sd_I_hat_kg_m2";
    if (np == 4) out += wheel_friction ? ",sd_c_hat_n_m,sd_d_hat_n_m_s" : ",sd_b_v_hat_n_s_per_m,sd_b_w_hat_n_m_s";
    out += '\n';
  }
  constexpr std::size_t kChunk = 1 << 16;
  out.reserve(kChunk + 1024);
  const int n = trace_column_count(np, q);
  double v[trace_column_count(4, 4)];
  for (const TraceRow& r : rows) {
    trace_row_values(r, np, v, q);
    for (int i = 0; i + 1 < n; ++i) {
      out += format_number(v[i]);
      out += ',';
    }
    out += r.saturated ? "1" : "0";
    if (with_believed) {
      for (double b : {r.believed.x, r.believed.y, r.believed.theta}) {
        out += ',';
        out += format_number(b);
      }
    }
    if (with_sd) {
      for (int i = 0; i < np; ++i) {
        out += ',';
        out += format_number(r.theta_sd(i));
      }
    }
    out += '\n';
    if (out.size() >= kChunk) {
      os.write(out.data(), static_cast<std::streamsize>(out.size()));
      out.clear();
    }
  }
  os.write(out.data(), static_cast<std::streamsize>(out.size()));
}

std::string trace_csv(const Trace& rows, int np, bool with_believed, bool wheel_friction, int q) {
  std::ostringstream os;
  write_trace_csv(os, rows, np, with_believed, wheel_friction, q);
  return std::move(os).str();
}

std::string summary_json(const Summary& s) {
  using nlohmann::json;
  auto triple = [](const ErrorTriple& e) {
    return json{{"x_e", e.x_e}, {"y_e", e.y_e}, {"theta_e", e.theta_e}};
  };
  json j;
  j["scenario"] = s.scenario;
  j["status"] = to_string(s.status);
  j["outcome"] = to_string(s.outcome);
  json w = json::array();
  for (const auto& x : s.warnings) w.push_back({{"code", x.code}, {"message", x.message}});
  j["warnings"] = w;
  j["message"] = s.message;
  j["t_end"] = s.t_end;
  j["final_error"] = triple(s.final_error);
  // n/a (null) when the run stopped before the window began
  j["max_abs_error_last_5s"] = s.last_5s_reached ? triple(s.max_abs_error_last_5s) : json(nullptr);
  j["rms_error"] = triple(s.rms_error);
  j["peak_abs_tau_bar"] = {s.peak_abs_tau_bar(0), s.peak_abs_tau_bar(1)};
  j["peak_abs_wheel_torque"] = {{"right", s.peak_abs_wheel_torque.right_n_m},
                                {"left", s.peak_abs_wheel_torque.left_n_m}};
  json th = json::array();
  for (int i = 0; i < s.num_params; ++i) th.push_back(s.final_theta_hat(i));
  j["final_theta_hat"] = th;
  json tm = json::array();
  for (int i = 0; i < std::max(3, s.internal_model_size); ++i) tm.push_back(s.final_tau_m_hat(i));
  j["final_tau_m_hat"] = tm;
  // 12 entries (13 with a 4-state internal model: the last slot is unused otherwise)
  json st = json::array();
  for (std::size_t i = 0; i < (s.internal_model_size > 3 ? kStateSize : kStateSize - 1); ++i)
    st.push_back(s.final_state[i]);
  j["final_state"] = st;
  j["integrator"] = {{"name", s.integrator.name},        {"rtol", s.integrator.rtol},
                     {"atol", s.integrator.atol},        {"step_s", s.integrator.step_s},
                     {"steps", s.integrator.steps},      {"rhs_evals", s.integrator.rhs_evals}};
  auto or_null = [](bool ok, double v) { return ok && std::isfinite(v) ? json(v) : json(nullptr); };
  const Convergence& c = s.convergence;
  j["convergence"] = {{"window_start_s", c.window_start_s},
                      {"rest_time_s", or_null(true, c.rest_time_s)},
                      {"window_reached", c.window_reached},
                      {"max_position_error_m", or_null(c.window_reached, c.max_position_error_m)},
                      {"max_heading_error_rad", or_null(c.window_reached, c.max_heading_error_rad)},
                      {"final_position_error_m", c.final_position_error_m},
                      {"position_tolerance_m", c.position_tolerance_m},
                      {"heading_tolerance_rad", c.heading_tolerance_rad}};
  if (s.has_obstacles) {
    j["min_clearance_m"] = s.min_clearance_m;
    j["collided_at_s"] = or_null(true, s.collided_at_s);
    j["collided_with"] = s.collided_with >= 0 ? json(s.collided_with) : json(nullptr);
    j["obstacles"] = s.obstacles;  // [[[x, y], ...], ...] [m], world frame
  }
  if (!std::isnan(s.duration_s_resolved)) j["duration_s_resolved"] = s.duration_s_resolved;
  j["corridor"] = {{"max_path_distance_m", or_null(true, s.corridor_max_path_distance_m)}};
  j["swing"] = {{"max_heading_excursion_rad", or_null(true, s.swing_max_heading_excursion_rad)}};
  j["min_theta_hat"] = {s.min_theta_hat(0), s.min_theta_hat(1)};
  // composite and least_squares only (null otherwise): sd null where not excited
  if (s.identification.available) {
    const Summary::Identification& id = s.identification;
    json par = json::object();
    for (int i = 0; i < s.num_params; ++i)
      par[theta_name(s, i)] = {{"value", s.final_theta_hat(i)},
                               {"sd", or_null(true, id.sd(i))},
                               {"excited", (id.excited >> i & 1u) != 0},
                               {"excited_fraction", id.excited_fraction(i)}};
    j["identification"] = {{"window_s", id.window_s},
                           {"min_excitation", id.min_excitation},
                           {"hold_unexcited", id.hold_unexcited},
                           {"information_min_eigenvalue", id.min_eigenvalue},
                           {"parameters", par}};
  } else {
    j["identification"] = nullptr;
  }
  j["long_run"] = {{"drift_window_start_s", s.drift_window_start_s},
                   {"estimate_drift_per_h", {{"M_hat_kg", s.estimate_drift_per_h(0)},
                                             {"I_hat_kg_m2", s.estimate_drift_per_h(1)}}},
                   {"peak_wheel_torque_window_n_m", s.peak_wheel_torque_window_n_m},
                   {"torque_chatter_rms_n_m", or_null(true, s.torque_chatter_rms_n_m)},
                   {"drift_window_peak_wheel_torque_n_m", s.drift_window_peak_wheel_torque_n_m},
                   {"drift_window_rms_position_error_m", s.drift_window_rms_position_error_m}};
  if (s.sensed)
    j["believed"] = {{"rms_error", triple(s.believed_rms_error)},
                     {"max_position_error_window_m", s.believed_max_position_error_window_m},
                     {"final_position_error_m", s.believed_final_position_error_m}};
  j["wall_time_s"] = s.wall_time_s;
  j["control_rate_hz"] = s.control_rate_hz;
  j["saturated_fraction"] = s.saturated_fraction;
  j["plant"] = {{"type", s.plant.type},
                {"model", s.plant.model},
                {"effective_mass_kg", s.plant.effective_mass_kg},
                {"effective_yaw_inertia_kg_m2", s.plant.effective_yaw_inertia_kg_m2},
                {"total_mass_kg", s.plant.total_mass_kg},
                {"max_tilt_rad", s.plant.max_tilt_rad},
                {"tipped_at_s", or_null(true, s.plant.tipped_at_s)},
                {"timestep_s", s.plant.timestep_s},
                {"wheel_radius_m", s.plant.wheel_radius_m},
                {"half_track_m", s.plant.half_track_m},
                {"torque_limit_n_m", std::isfinite(s.plant.torque_limit_n_m)
                                         ? nlohmann::json(s.plant.torque_limit_n_m)
                                         : nlohmann::json("unlimited")}};
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void ensure_writable_dir(const std::string& dir) {
  // checks without creating anything: the directory, or its nearest existing ancestor, must be a
  // writable directory
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec);
  while (!p.empty() && !fs::exists(p, ec) && p.has_parent_path() && p.parent_path() != p)
    p = p.parent_path();
  if (!fs::is_directory(p, ec))
    throw InvalidInput("--out", dir, "cannot create output directory: Not a directory");
  if (::access(p.c_str(), W_OK) != 0)
    throw InvalidInput("--out", dir, "output directory is not writable");
}

AtomicFileSet::AtomicFileSet(std::string dir) : dir_(std::move(dir)) { ensure_writable_dir(dir_); }

AtomicFileSet::~AtomicFileSet() {
  if (committed_) return;
  std::error_code ec;
  for (const auto& [tmp, final_name] : staged_) fs::remove(tmp, ec);
}

std::string AtomicFileSet::temp_path(const std::string& name) {
  // the directory is created only once there is something to put in it
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw InvalidInput("--out", dir_,
                       "cannot create output directory" + (ec ? ": " + ec.message() : std::string()));
  const std::string tmp =
      (fs::path(dir_) / ("." + name + ".tmp." + std::to_string(::getpid()))).string();
  staged_.emplace_back(tmp, (fs::path(dir_) / name).string());
  return tmp;
}

void AtomicFileSet::write(const std::string& name, const std::string& content) {
  const std::string tmp = temp_path(name);
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  out << content;
  out.close();
  if (!out) throw InvalidInput("--out", dir_, "cannot write " + name);
}

void AtomicFileSet::remove_on_commit(const std::string& name) {
  stale_.push_back((fs::path(dir_) / name).string());
}

void AtomicFileSet::commit() {
  for (const auto& f : stale_) {
    std::error_code ec;
    fs::remove(f, ec);
  }
  for (const auto& [tmp, final_name] : staged_) {
    std::error_code ec;
    if (!fs::exists(tmp, ec)) continue;  // a staged name that was never produced
    fs::rename(tmp, final_name, ec);
    if (ec) throw InvalidInput("--out", dir_, "cannot rename into place: " + ec.message());
  }
  committed_ = true;
}

}  // namespace nhtrack
