// nhtrack run | show | validate | list
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "common.hpp"
#include "figures.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/output.hpp"
#include "replay_html.hpp"

namespace fs = std::filesystem;

namespace nhtrack::cli {
namespace {

std::string first_comment_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("# ", 0) == 0) return line.substr(2);
  return "";
}

void print_summary(const Summary& s, std::ostream& os) {
  os << outcome_line(s) << "\n";
  const Convergence& c = s.convergence;
  if (s.outcome != Outcome::kDiverged)
    os << "  goal: within " << fmt(c.position_tolerance_m) << " m and " << fmt(c.heading_tolerance_rad)
       << " rad over t >= " << fmt(c.window_start_s, 6) << " s; max there "
       << fmt(c.max_position_error_m) << " m and " << fmt(c.max_heading_error_rad) << " rad\n";
  for (const auto& w : s.warnings) os << "  warning: " << w.code << ": " << w.message << "\n";
  os << "  " << to_string(s.status) << ", t_end = " << fmt(s.t_end, 6) << " s, "
     << s.integrator.name << " " << s.integrator.steps << " steps, " << s.integrator.rhs_evals
     << " rhs evals, " << fmt(s.wall_time_s * 1e3, 3) << " ms\n";
  auto tri = [&](const char* label, const ErrorTriple& e, bool valid) {
    os << "  " << label;
    if (!valid) {
      os << "n/a (the run stopped at t = " << fmt(s.t_end, 6) << " s)\n";
      return;
    }
    os << "x_e = " << fmt(e.x_e) << " m, y_e = " << fmt(e.y_e) << " m, theta_e = " << fmt(e.theta_e)
       << " rad\n";
  };
  tri("final error:          ", s.final_error, true);
  tri("max |error| last 5 s: ", s.max_abs_error_last_5s, s.last_5s_reached);
  tri("rms error:            ", s.rms_error, true);
  os << "  peak |tau_bar| = " << fmt(s.peak_abs_tau_bar(0)) << " N, " << fmt(s.peak_abs_tau_bar(1))
     << " N m; peak |wheel torque| right " << fmt(s.peak_abs_wheel_torque.right_n_m) << ", left "
     << fmt(s.peak_abs_wheel_torque.left_n_m) << " N m\n";
  os << "  final M_hat = " << fmt(s.final_theta_hat(0)) << " kg, I_hat = "
     << fmt(s.final_theta_hat(1)) << " kg m^2";
  if (s.num_params == 4 && s.wheel_friction)
    os << ", c_hat = " << fmt(s.final_theta_hat(2)) << " N m, d_hat = " << fmt(s.final_theta_hat(3))
       << " N m s";
  else if (s.num_params == 4)
    os << ", b_v_hat = " << fmt(s.final_theta_hat(2)) << ", b_w_hat = " << fmt(s.final_theta_hat(3));
  os << "; tau_m_hat = (" << fmt(s.final_tau_m_hat(0)) << ", " << fmt(s.final_tau_m_hat(1)) << ", "
     << fmt(s.final_tau_m_hat(2));
  if (s.internal_model_size > 3) os << ", " << fmt(s.final_tau_m_hat(3));
  os << ")\n";
}

}  // namespace

int cmd_run(const RunArgs& a) {
  const Scenario sc = load_with_plant(a.scenario, a.sets, a.plant);
  const std::string out = a.out.empty() ? "out/" + sc.name : a.out;
  AtomicFileSet files(out);  // checks the directory before any work

  const SimResult res = simulate(sc);
  const Summary& s = res.summary;
  const int np = s.num_params;
  const std::string summary_text = summary_json(s);
  files.write("summary.json", summary_text);
  // physics runs are shown beside the ideal model under the same controller and rate
  std::string ideal_csv;
  if (sc.plant.kind == PlantKind::kMujoco) {
    // the ideal model of the MJCF: its effective M and I (the scenario's robot block may
    // describe another robot; r and R must already match the model)
    Scenario ideal = sc;
    ideal.plant.kind = PlantKind::kIdeal;
    ideal.robot.mass_kg = s.plant.effective_mass_kg;
    ideal.robot.yaw_inertia_kg_m2 = s.plant.effective_yaw_inertia_kg_m2;
    ideal.actuator_limits.wheel_torque_n_m = s.plant.torque_limit_n_m;  // the model's limits too
    const SimResult ir = simulate(ideal);
    files.write("summary_ideal.json", summary_json(ir.summary));
    ideal_csv = files.temp_path("trace_ideal.csv");
    std::ofstream f(ideal_csv, std::ios::binary);
    write_trace_csv(f, ir.trace, np, ir.summary.sensed, ir.summary.wheel_friction,
                    ir.summary.internal_model_size);
    if (!f) throw InvalidInput("--out", out, "cannot write trace_ideal.csv");
  }
  const std::string csv_tmp = files.temp_path("trace.csv");
  {
    std::ofstream f(csv_tmp, std::ios::binary);
    write_trace_csv(f, res.trace, np, res.summary.sensed, res.summary.wheel_friction,
                    res.summary.internal_model_size, res.summary.identification.available);
    if (!f) throw InvalidInput("--out", out, "cannot write trace.csv");
  }
  // replay.html: read back from the staged files, as animate and compare read a run directory
  std::string replay_note;
  if (a.no_replay) {
    replay_note = "replay skipped (--no-replay)";
  } else {
    try {
      ReplayRun rr;
      rr.label = sc.name;
      read_summary_json(summary_text, out + "/summary.json", rr);
      rr.track = read_trace_csv(csv_tmp, out + "/trace.csv");
      if (!ideal_csv.empty()) rr.ideal = read_trace_csv(ideal_csv, out + "/trace_ideal.csv");
      const std::string title =
          sc.name + (ideal_csv.empty()
                         ? ""
                         : " on MuJoCo at " + fmt(sc.control.rate_hz, 5) +
                               " Hz, with the ideal model (the MJCF's effective M = " +
                               fmt(s.plant.effective_mass_kg, 4) + " kg, I = " +
                               fmt(s.plant.effective_yaw_inertia_kg_m2, 4) + " kg m²) as a ghost");
      files.write("replay.html", replay_html({rr}, ReplayKind::kRun, title));
    } catch (const InvalidInput& e) {  // the run's own files: not the user's input
      std::cerr << "nhtrack: warning: replay failed: " << e.what() << "\n";
      replay_note = "replay failed (see above)";
    }
  }
  if (!replay_note.empty()) files.remove_on_commit("replay.html");
  std::string figure_note;
  if (a.no_figure) {
    figure_note = "figure skipped (--no-figure)";
  } else if (find_gnuplot().empty()) {
    figure_note =
        "figure skipped: gnuplot not found on PATH (install it with `apt-get install "
        "gnuplot-nox`)";
  } else {
    FigureRequest fr;
    fr.title = outcome_line(s);
    fr.trace_csv = csv_tmp;
    fr.png_out = files.temp_path("figure.png");
    fr.svg_out = files.temp_path("figure.svg");
    fr.num_params = np;
    if (s.identification.available)
      fr.sd_mass_column = trace_column_count(np, s.internal_model_size) + (s.sensed ? 3 : 0) + 1;
    fr.true_mass_kg = s.plant.effective_mass_kg;
    fr.true_inertia_kg_m2 = s.plant.effective_yaw_inertia_kg_m2;
    fr.heading_stride = std::max(1, static_cast<int>(std::lround(2.0 / sc.output_dt_s)));
    if (!res.trace.empty()) {
      const TraceRow& last = res.trace.back();
      fr.end_x = last.pose.x;
      fr.end_y = last.pose.y;
      fr.goal_x = last.ref.x;
      fr.goal_y = last.ref.y;
      fr.have_ends = true;
    }
    if (!ideal_csv.empty()) {
      fr.overlay_csv = ideal_csv;
      fr.label = "MuJoCo";
      fr.overlay_label = "ideal model";
      fr.true_label = "MuJoCo effective";
      fr.title = sc.name + " on MuJoCo at " + fmt(sc.control.rate_hz, 5) +
                 " Hz vs the ideal model: " + outcome_words(s.outcome) + ": " +
                 fmt(s.convergence.final_position_error_m, 3) + " m and " +
                 fmt(std::abs(s.final_error.theta_e), 3) + " rad at t = " + fmt(s.t_end, 6) + " s";
    }
    fr.obstacles = s.obstacles;
    const std::string err = render_run_figure(fr);
    if (!err.empty()) {
      std::cerr << "nhtrack: warning: figure failed: " << err << "\n";
      figure_note = "figure failed (see above)";
      std::remove(fr.png_out.c_str());
      std::remove(fr.svg_out.c_str());
    }
  }
  // files this run did not produce must not survive from an earlier run in the same directory
  if (!figure_note.empty()) {
    files.remove_on_commit("figure.png");
    files.remove_on_commit("figure.svg");
  }
  if (ideal_csv.empty()) {
    files.remove_on_commit("trace_ideal.csv");
    files.remove_on_commit("summary_ideal.json");
  }
  files.commit();
  print_summary(s, std::cout);
  if (s.control_rate_hz > 0 || s.saturated_fraction > 0)
    std::cout << "  control " << (s.control_rate_hz > 0 ? fmt(s.control_rate_hz, 6) + " Hz" : "continuous")
              << ", saturated " << fmt(100 * s.saturated_fraction, 3) << " % of the time\n";
  if (s.plant.type == "mujoco")
    std::cout << "  plant " << s.plant.model << ": effective M = " << fmt(s.plant.effective_mass_kg)
              << " kg, I = " << fmt(s.plant.effective_yaw_inertia_kg_m2) << " kg m^2, max tilt "
              << fmt(s.plant.max_tilt_rad) << " rad\n";
  std::cout << "  wrote " << out << "/{trace.csv, summary.json"
            << (ideal_csv.empty() ? "" : ", trace_ideal.csv, summary_ideal.json")
            << (figure_note.empty() ? ", figure.png, figure.svg" : "")
            << (replay_note.empty() ? ", replay.html" : "") << "}\n";
  if (!figure_note.empty()) std::cout << "  " << figure_note << "\n";
  if (!replay_note.empty()) std::cout << "  " << replay_note << "\n";
  if (s.status != Status::kOk)
    std::cerr << "nhtrack: run " << (s.status == Status::kDiverged ? "diverged" : "stopped") << ": "
              << s.message << "\n";
  return run_exit_code(s, a.strict);
}

int cmd_show(const std::string& scenario, const std::vector<std::string>& sets,
             const std::string& plant) {
  const Scenario sc = load_with_plant(scenario, sets, plant);
  std::cout << scenario_to_yaml(sc);
  return kExitOk;
}

int cmd_validate(const std::string& scenario) {
  std::string note;
  const std::string path = resolve_scenario(scenario, &note);
  if (!note.empty()) std::cerr << "nhtrack: " << note << "\n";
  const Scenario sc = load_scenario_file(path);
  std::cout << path << ": ok (scenario '" << sc.name << "', reference " << to_string(sc.reference.kind)
            << ", controller " << to_string(sc.velocity_controller.kind) << ", "
            << fmt(sc.duration_s, 6) << " s; goal within " << fmt(sc.goal.position_tolerance_m)
            << " m and " << fmt(sc.goal.heading_tolerance_rad) << " rad)\n";
  const std::vector<RunWarning> w = scenario_warnings(sc);
  for (const RunWarning& x : w) std::cerr << "nhtrack: warning " << x.code << ": " << x.message << "\n";
  return w.empty() ? kExitOk : kExitWarning;
}

int cmd_list() {
  const std::string dir = builtin_scenario_dir();
  std::cout << "built-in scenarios" << (dir.empty() ? " (scenario directory not found)" : " (read from " + dir + ")")
            << ":\n";
  for (const auto& n : builtin_scenario_names()) {
    const std::string d = dir.empty() ? "" : first_comment_line(dir + "/" + n + ".yaml");
    std::printf("  %-16s %s\n", n.c_str(), d.c_str());
  }
  std::string models;
  try {
    models = resolve_model_path(PlantSpec{});
  } catch (const InvalidInput&) {
    models = "(not found)";
  }
  std::cout << "references (reference.type):\n"
               "  line              straight line at constant speed (paper Case 1)\n"
               "  circle            circle at constant speed, ccw or cw\n"
               "  garage            back-into-garage parking (paper Case 2)\n"
               "  parallel_parking  parallel parking with a, b, c (paper Case 3)\n"
               "  fixed_pose        regulation to a fixed pose\n"
               "  piecewise         pieces of line, arc, turn, hold, parallel and the three below,\n"
               "                    continuous in pose\n"
               "  expression        x(t), y(t) as formulas in t, exact derivatives (GiNaC)\n"
               "  samples           time-stamped samples from a CSV file, quintic spline\n"
               "  waypoints         a smooth path through points, timed by a speed profile\n"
               "velocity controllers (velocity_controller.type):\n"
               "  paper             time-varying law (14a)-(14b) of the paper\n"
               "  kanayama          Kanayama et al. (1990)\n"
               "torque controllers (torque_controller.adaptive):\n"
               "  true              adaptive computed torque (18)-(20) with internal model\n"
               "  false             computed torque with fixed estimates, no disturbance model\n"
               "plants (plant.type, or --plant):\n"
               "  ideal             the reduced model (6), continuous or sampled-data\n"
               "  mujoco            MuJoCo 2.2 physics (shipped model "
            << models
            << ", or an MJCF file)\n"
               "integrators (integrator.method):\n"
               "  auto              dopri5 on waypoints and manoeuvres (paths timed by a speed\n"
               "                    profile), dop853 otherwise (default)\n"
               "  dop853            adaptive Dormand-Prince 8(5,3) with 7th-order dense output\n"
               "  dopri5            adaptive Dormand-Prince 5(4) with dense output\n"
               "  rk4               classical Runge-Kutta, fixed step\n";
  return kExitOk;
}

}  // namespace nhtrack::cli
