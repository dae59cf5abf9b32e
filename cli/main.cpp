// nhtrack: a thin command-line layer over the library.
//
// Exit codes: 0 success, 2 bad input (scenario, flag, file, directory), 3 numerical failure
// (the run diverged; its partial trace and summary are kept), 1 internal error.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "figures.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/output.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "nhtrack/sim/sweep.hpp"
#include <unistd.h>

namespace fs = std::filesystem;
using namespace nhtrack;

namespace {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitDiverged = 3;

struct Subcommand {
  const char* name;
  const char* description;
};

const Subcommand kSubcommands[] = {
    {"run", "simulate a scenario; write trace.csv, summary.json and the paper's figure"},
    {"show", "print the effective scenario (defaults, then file, then --set) as YAML"},
    {"list", "list the built-in scenarios, references and controllers"},
    {"validate", "check a scenario file without running it"},
    {"compare", "overlay the errors and torques of finished runs; print a Markdown table"},
    {"sweep", "run many variants of a scenario on all cores; write runs.csv and sweep.json"},
    {"merge", "combine sweep shards into the result of the unsharded sweep"},
};

std::vector<Override> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  for (const auto& s : sets) out.push_back(parse_override(s));
  return out;
}

std::string first_comment_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("# ", 0) == 0) return line.substr(2);
  return "";
}

std::string fmt(double v, int prec = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", prec, v);
  return buf;
}

void print_summary(const Summary& s, std::ostream& os) {
  os << "scenario " << s.scenario << ": " << to_string(s.status) << ", t_end = " << fmt(s.t_end, 6)
     << " s, " << s.integrator.name << " " << s.integrator.steps << " steps, "
     << s.integrator.rhs_evals << " rhs evals, " << fmt(s.wall_time_s * 1e3, 3) << " ms\n";
  if (!s.message.empty()) os << "  " << s.message << "\n";
  auto tri = [&](const char* label, const ErrorTriple& e) {
    os << "  " << label << "x_e = " << fmt(e.x_e) << " m, y_e = " << fmt(e.y_e)
       << " m, theta_e = " << fmt(e.theta_e) << " rad\n";
  };
  tri("final error:          ", s.final_error);
  tri("max |error| last 5 s: ", s.max_abs_error_last_5s);
  tri("rms error:            ", s.rms_error);
  os << "  peak |tau_bar| = " << fmt(s.peak_abs_tau_bar(0)) << " N, " << fmt(s.peak_abs_tau_bar(1))
     << " N m; peak |wheel torque| right " << fmt(s.peak_abs_wheel_torque.right_n_m) << ", left "
     << fmt(s.peak_abs_wheel_torque.left_n_m) << " N m\n";
  os << "  final M_hat = " << fmt(s.final_theta_hat(0)) << " kg, I_hat = "
     << fmt(s.final_theta_hat(1)) << " kg m^2";
  if (s.num_params == 4)
    os << ", b_v_hat = " << fmt(s.final_theta_hat(2)) << ", b_w_hat = " << fmt(s.final_theta_hat(3));
  os << "; tau_m_hat = (" << fmt(s.final_tau_m_hat(0)) << ", " << fmt(s.final_tau_m_hat(1)) << ", "
     << fmt(s.final_tau_m_hat(2)) << ")\n";
}

// --plant ideal | mujoco | mujoco:PATH.xml, as overrides after the --set ones
std::vector<Override> plant_overrides(const std::string& plant) {
  if (plant.empty()) return {};
  if (plant == "ideal") return {{"plant.type", "ideal"}};
  if (plant == "mujoco") return {{"plant.type", "mujoco"}};
  if (plant.rfind("mujoco:", 0) == 0 && plant.size() > 7)
    return {{"plant.type", "mujoco"}, {"plant.model", plant.substr(7)}};
  throw InvalidInput("--plant", plant, "must be ideal, mujoco or mujoco:PATH.xml");
}

// loads with --set and --plant; a mujoco plant without a control rate gets 1000 Hz, said aloud
Scenario load_with_plant(const std::string& scenario, const std::vector<std::string>& sets,
                         const std::string& plant) {
  auto ov = parse_overrides(sets);
  const auto po = plant_overrides(plant);
  ov.insert(ov.end(), po.begin(), po.end());
  const std::string path = resolve_scenario(scenario);
  try {
    return load_scenario_file(path, ov);
  } catch (const InvalidInput& e) {
    if (po.empty() || e.field() != "control.rate_hz" || e.value() != "continuous") throw;
  }
  std::cerr << "nhtrack: --plant " << plant
            << ": the scenario sets no control.rate_hz; using 1000 Hz\n";
  ov.push_back({"control.rate_hz", "1000"});
  return load_scenario_file(path, ov);
}

// --- run -------------------------------------------------------------------------------
struct RunArgs {
  std::string scenario;
  std::string out;
  std::vector<std::string> sets;
  std::string plant;
  bool no_figure = false;
};

int cmd_run(const RunArgs& a) {
  const Scenario sc = load_with_plant(a.scenario, a.sets, a.plant);
  const std::string out = a.out.empty() ? "out/" + sc.name : a.out;
  AtomicFileSet files(out);  // checks the directory before any work

  const SimResult res = simulate(sc);
  const Summary& s = res.summary;
  const int np = s.num_params;
  files.write("summary.json", summary_json(s));
  // physics runs are shown beside the ideal model under the same controller and rate
  std::string ideal_csv;
  if (sc.plant.kind == PlantKind::kMujoco) {
    Scenario ideal = sc;
    ideal.plant.kind = PlantKind::kIdeal;
    ideal.actuator_limits.wheel_torque_n_m = s.plant.torque_limit_n_m;  // the model's limits too
    const SimResult ir = simulate(ideal);
    files.write("summary_ideal.json", summary_json(ir.summary));
    ideal_csv = files.temp_path("trace_ideal.csv");
    std::ofstream f(ideal_csv, std::ios::binary);
    f << trace_csv(ir.trace, np);
    if (!f) throw InvalidInput("--out", out, "cannot write trace_ideal.csv");
  }
  const std::string csv_tmp = files.temp_path("trace.csv");
  {
    std::ofstream f(csv_tmp, std::ios::binary);
    f << trace_csv(res.trace, np);
    if (!f) throw InvalidInput("--out", out, "cannot write trace.csv");
  }
  std::string figure_note;
  if (a.no_figure) {
    figure_note = "figure skipped (--no-figure)";
  } else if (cli::find_gnuplot().empty()) {
    figure_note =
        "figure skipped: gnuplot not found on PATH (install it with `apt-get install "
        "gnuplot-nox`)";
  } else {
    cli::FigureRequest fr;
    fr.title = sc.name + " (" + to_string(s.status) + ")";
    fr.trace_csv = csv_tmp;
    fr.png_out = files.temp_path("figure.png");
    fr.svg_out = files.temp_path("figure.svg");
    fr.num_params = np;
    fr.true_mass_kg = sc.robot.mass_kg;
    fr.true_inertia_kg_m2 = sc.robot.yaw_inertia_kg_m2;
    fr.heading_stride = std::max(1, static_cast<int>(std::lround(2.0 / sc.output_dt_s)));
    if (!ideal_csv.empty()) {
      fr.overlay_csv = ideal_csv;
      fr.label = "MuJoCo";
      fr.overlay_label = "ideal model";
      fr.title = sc.name + " on MuJoCo at " + fmt(sc.control.rate_hz, 5) + " Hz vs the ideal model (" +
                 to_string(s.status) + ")";
    }
    const std::string err = cli::render_run_figure(fr);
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
            << (figure_note.empty() ? ", figure.png, figure.svg" : "") << "}\n";
  if (!figure_note.empty()) std::cout << "  " << figure_note << "\n";
  if (s.status == Status::kDiverged) {
    std::cerr << "nhtrack: run diverged: " << s.message << "\n";
    return kExitDiverged;
  }
  if (s.status != Status::kOk) {
    std::cerr << "nhtrack: run stopped: " << s.message << "\n";
    return kExitDiverged;
  }
  return kExitOk;
}

// --- show / validate / list ------------------------------------------------------------
int cmd_show(const std::string& scenario, const std::vector<std::string>& sets,
             const std::string& plant) {
  const Scenario sc = load_with_plant(scenario, sets, plant);
  std::cout << scenario_to_yaml(sc);
  return kExitOk;
}

int cmd_validate(const std::string& file) {
  if (!fs::exists(file))
    throw InvalidInput("scenario", file, "cannot read file (missing or not a regular file)",
                       SourceLocation{file, 0, 0});
  const Scenario sc = load_scenario_file(file);
  std::cout << file << ": ok (scenario '" << sc.name << "', reference " << to_string(sc.reference.kind)
            << ", controller " << to_string(sc.velocity_controller.kind) << ", "
            << fmt(sc.duration_s, 6) << " s)\n";
  return kExitOk;
}

int cmd_list() {
  const std::string dir = builtin_scenario_dir();
  std::cout << "built-in scenarios" << (dir.empty() ? " (scenario directory not found)" : " (" + dir + ")")
            << ":\n";
  for (const auto& n : builtin_scenario_names()) {
    const std::string d = dir.empty() ? "" : first_comment_line(dir + "/" + n + ".yaml");
    std::printf("  %-12s %s\n", n.c_str(), d.c_str());
  }
  std::cout << "references (reference.type):\n"
               "  line              straight line at constant speed (paper Case 1)\n"
               "  circle            circle at constant speed, ccw or cw\n"
               "  garage            back-into-garage parking (paper Case 2)\n"
               "  parallel_parking  parallel parking with a, b, c (paper Case 3)\n"
               "  fixed_pose        regulation to a fixed pose\n"
               "  piecewise         pieces of line, arc, turn, hold, parallel, continuous in pose\n"
               "velocity controllers (velocity_controller.type):\n"
               "  paper             time-varying law (14a)-(14b) of the paper\n"
               "  kanayama          Kanayama et al. (1990)\n"
               "torque controllers (torque_controller.adaptive):\n"
               "  true              adaptive computed torque (18)-(20) with internal model\n"
               "  false             computed torque with fixed estimates, no disturbance model\n"
               "plants (plant.type, or --plant):\n"
               "  ideal             the reduced model (6), continuous or sampled-data\n"
               "  mujoco            MuJoCo 2.2 physics (shipped models/diffdrive.xml or an MJCF file)\n"
               "integrators (integrator.method):\n"
               "  dopri5            adaptive Dormand-Prince 5(4) with dense output (default)\n"
               "  rk4               classical Runge-Kutta, fixed step\n";
  return kExitOk;
}

// --- compare ---------------------------------------------------------------------------
int cmd_compare(const std::vector<std::string>& dirs, const std::string& out_dir, bool no_figure) {
  struct Loaded {
    std::string dir, label;
    nlohmann::json s;
  };
  std::vector<Loaded> runs;
  for (const auto& d : dirs) {
    const std::string sj = (fs::path(d) / "summary.json").string();
    const std::string tc = (fs::path(d) / "trace.csv").string();
    std::ifstream in(sj);
    if (!in) throw InvalidInput("compare", d, "has no summary.json (is it a finished run directory?)");
    if (!fs::exists(tc)) throw InvalidInput("compare", d, "has no trace.csv");
    nlohmann::json j;
    try {
      in >> j;
    } catch (const std::exception& e) {
      throw InvalidInput("compare", sj, std::string("is not valid JSON: ") + e.what());
    }
    for (const char* k : {"scenario", "status", "final_error", "max_abs_error_last_5s", "rms_error",
                          "peak_abs_wheel_torque", "final_theta_hat"})
      if (!j.contains(k)) throw InvalidInput("compare", sj, std::string("lacks key ") + k);
    runs.push_back({d, fs::path(d).lexically_normal().filename().string(), j});
    if (runs.back().label.empty()) runs.back().label = d;
  }
  AtomicFileSet files(out_dir);
  std::ostringstream md;
  md << "| run | scenario | status | final abs(x_e) [m] | final abs(y_e) [m] | final abs(θ_e) [rad] | "
        "max abs(error) last 5 s (x_e, y_e, θ_e) | rms (x_e, y_e, θ_e) | peak abs(τ) right, left "
        "[N m] | final Θ̂ |\n|---|---|---|---|---|---|---|---|---|---|\n";
  auto abs3 = [](const nlohmann::json& e) {
    return fmt(std::abs(e["x_e"].get<double>())) + ", " + fmt(std::abs(e["y_e"].get<double>())) +
           ", " + fmt(std::abs(e["theta_e"].get<double>()));
  };
  for (const auto& r : runs) {
    try {
    const auto& s = r.s;
    std::string th;
    for (const auto& v : s["final_theta_hat"]) th += (th.empty() ? "" : ", ") + fmt(v.get<double>());
    md << "| " << r.label << " | " << s["scenario"].get<std::string>() << " | "
       << s["status"].get<std::string>() << " | "
       << fmt(std::abs(s["final_error"]["x_e"].get<double>())) << " | "
       << fmt(std::abs(s["final_error"]["y_e"].get<double>())) << " | "
       << fmt(std::abs(s["final_error"]["theta_e"].get<double>())) << " | "
       << abs3(s["max_abs_error_last_5s"]) << " | " << abs3(s["rms_error"]) << " | "
       << fmt(s["peak_abs_wheel_torque"]["right"].get<double>()) << ", "
       << fmt(s["peak_abs_wheel_torque"]["left"].get<double>()) << " | " << th << " |\n";
    } catch (const nlohmann::json::exception& e) {
      throw InvalidInput("compare", (fs::path(r.dir) / "summary.json").string(),
                         std::string("has a field of the wrong type: ") + e.what());
    }
  }
  files.write("compare.md", md.str());
  std::string note;
  if (no_figure) {
    note = "figure skipped (--no-figure)";
  } else if (cli::find_gnuplot().empty()) {
    note = "figure skipped: gnuplot not found on PATH (install it with `apt-get install gnuplot-nox`)";
  } else {
    std::vector<cli::CompareRun> cr;
    for (const auto& r : runs) cr.push_back({r.label, (fs::path(r.dir) / "trace.csv").string()});
    const std::string png = files.temp_path("compare.png"), svg = files.temp_path("compare.svg");
    const std::string err = cli::render_compare_figure(cr, png, svg);
    if (!err.empty()) {
      std::cerr << "nhtrack: warning: figure failed: " << err << "\n";
      note = "figure failed (see above)";
      std::remove(png.c_str());  // a partial figure is not an output
      std::remove(svg.c_str());
    }
  }
  if (!note.empty()) {  // no stale figure from an earlier compare into the same directory
    files.remove_on_commit("compare.png");
    files.remove_on_commit("compare.svg");
  }
  files.commit();
  std::cout << md.str();
  std::cout << "\nwrote " << out_dir << "/{compare.md" << (note.empty() ? ", compare.png, compare.svg" : "")
            << "}\n";
  if (!note.empty()) std::cout << note << "\n";
  return kExitOk;
}

// --- sweep / merge -----------------------------------------------------------------------
struct SweepArgs {
  std::string scenario;
  long runs = 0;
  std::uint64_t seed = 0;
  bool seed_given = false;
  std::vector<std::string> vary;
  std::vector<std::string> sets;
  int threads = 0;
  std::string shard = "1/1";
  std::string out;
  std::string plant;
};

int cmd_sweep(const SweepArgs& a) {
  const Scenario base = load_with_plant(a.scenario, a.sets, a.plant);
  std::vector<VarySpec> specs;
  for (const auto& v : a.vary) {
    specs.push_back(parse_vary(v, base));
    for (std::size_t i = 0; i + 1 < specs.size(); ++i)
      if (specs[i].key == specs.back().key)
        throw InvalidInput("--vary", v, "varies " + specs.back().key + " a second time (first: " +
                                            specs[i].text + ")");
  }
  SweepOptions opt;
  opt.seed = a.seed;
  opt.threads = a.threads;
  {
    const auto slash = a.shard.find('/');
    int k = 0, m = 0;
    bool ok = slash != std::string::npos;
    if (ok) {
      try {
        std::size_t p1 = 0, p2 = 0;
        k = std::stoi(a.shard.substr(0, slash), &p1);
        m = std::stoi(a.shard.substr(slash + 1), &p2);
        ok = p1 == slash && p2 == a.shard.size() - slash - 1;
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok || m < 1 || k < 1 || k > m)
      throw InvalidInput("--shard", a.shard, "must be K/M with 1 <= K <= M (e.g. 2/8)");
    opt.shard_index = k;
    opt.shard_count = m;
  }
  long g = 1;
  bool all_grid = !specs.empty();
  for (const auto& s : specs) {
    if (s.kind == VarySpec::Kind::kGrid) g *= static_cast<long>(s.values.size());
    else all_grid = false;
  }
  opt.runs = a.runs > 0 ? a.runs : (all_grid ? g : 0);
  if (opt.runs <= 0)
    throw InvalidInput("--runs", std::to_string(a.runs),
                       "must be > 0 (it may be omitted only when every --vary is a grid)");
  if (!all_grid && !a.seed_given)
    throw InvalidInput("--seed", "(missing)", "is required when a --vary draws random values");
  if (a.threads < 0) throw InvalidInput("--threads", std::to_string(a.threads), "must be >= 0 (0 = all cores)");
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
  files.commit();
  long failed = 0;
  for (const auto& row : r.rows) failed += row.status != "ok";
  std::cout << "sweep " << base.name << ": " << r.rows.size() << " runs (shard " << a.shard << "), "
            << failed << " failed, " << fmt(r.wall_time_s, 4) << " s on " << r.threads
            << " threads, " << fmt(static_cast<double>(r.rows.size()) / r.wall_time_s, 4)
            << " runs/s\n  wrote " << out << "/{runs.csv, sweep.json}\n";
  return kExitOk;
}

int cmd_merge(const std::vector<std::string>& dirs, const std::string& out) {
  std::string csv, js;
  merge_sweeps(dirs, csv, js);
  AtomicFileSet files(out);
  files.write("runs.csv", csv);
  files.write("sweep.json", js);
  files.commit();
  std::cout << "merged " << dirs.size() << " shard(s) into " << out << "/{runs.csv, sweep.json}\n";
  return kExitOk;
}

// "did you mean" for an unknown option of a subcommand
std::string suggest_option(const CLI::App* sub, const std::string& arg) {
  std::vector<std::string> names;
  for (const CLI::Option* o : sub->get_options()) {
    for (const auto& l : o->get_lnames()) names.push_back("--" + l);
    for (const auto& s : o->get_snames()) names.push_back("-" + s);
  }
  std::string key = arg.substr(0, arg.find('='));
  return nearest(key, names);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"nhtrack: adaptive tracking control of nonholonomic mobile robots by computed torque"};
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();
  app.set_help_all_flag("--help-all", "help for every subcommand");

  RunArgs ra;
  auto* run = app.add_subcommand("run", kSubcommands[0].description);
  run->add_option("scenario", ra.scenario, "built-in name (line, garage, parallel, circle, regulation) or YAML path")
      ->required();
  run->add_option("--out", ra.out, "output directory")->default_str("out/<scenario name>");
  run->add_option("--set", ra.sets, "override KEY=VALUE (dotted key, YAML value); repeatable");
  run->add_option("--plant", ra.plant, "ideal, mujoco (shipped models/diffdrive.xml) or mujoco:PATH.xml")
      ->default_str("the scenario's plant.type");
  run->add_flag("--no-figure", ra.no_figure, "skip the figure");

  std::string show_scenario;
  std::vector<std::string> show_sets;
  auto* show = app.add_subcommand("show", kSubcommands[1].description);
  show->add_option("scenario", show_scenario, "built-in name or YAML path")->required();
  show->add_option("--set", show_sets, "override KEY=VALUE; repeatable");
  std::string show_plant;
  show->add_option("--plant", show_plant, "ideal, mujoco or mujoco:PATH.xml");

  auto* list = app.add_subcommand("list", kSubcommands[2].description);

  std::string validate_file;
  auto* validate = app.add_subcommand("validate", kSubcommands[3].description);
  validate->add_option("file", validate_file, "scenario YAML file")->required();

  std::vector<std::string> compare_dirs;
  std::string compare_out = "out/compare";
  bool compare_no_figure = false;
  auto* compare = app.add_subcommand("compare", kSubcommands[4].description);
  compare->add_option("dirs", compare_dirs, "run directories (each with trace.csv, summary.json)")
      ->required()
      ->expected(1, -1);
  compare->add_option("--out", compare_out, "output directory for compare.md and the figure");
  compare->add_flag("--no-figure", compare_no_figure, "skip the figure");

  SweepArgs sa;
  auto* sweep = app.add_subcommand("sweep", kSubcommands[5].description);
  sweep->add_option("scenario", sa.scenario, "built-in name or YAML path")->required();
  sweep->add_option("--runs", sa.runs, "number of runs N (default: the grid size when every --vary is a grid)");
  sweep->add_option("--seed", sa.seed, "seed S; run i draws from splitmix64(S, i)")
      ->each([&](const std::string&) { sa.seed_given = true; });
  sweep->add_option("--vary", sa.vary,
                    "KEY=uniform(LO,HI) | KEY=rel(F or F%) | KEY=normal(MEAN,SD) | KEY=grid(V1,...); repeatable");
  sweep->add_option("--set", sa.sets, "override KEY=VALUE for every run; repeatable");
  sweep->add_option("--threads", sa.threads, "worker threads (0 = all cores)");
  sweep->add_option("--plant", sa.plant, "ideal, mujoco or mujoco:PATH.xml");
  sweep->add_option("--shard", sa.shard, "run only shard K of M (K/M)");
  sweep->add_option("--out", sa.out, "output directory")->default_str("out/sweep-<scenario name>");

  std::vector<std::string> merge_dirs;
  std::string merge_out = "out/merged";
  auto* merge = app.add_subcommand("merge", kSubcommands[6].description);
  merge->add_option("dirs", merge_dirs, "shard output directories")->required()->expected(1, -1);
  merge->add_option("--out", merge_out, "output directory");

  // unknown subcommand: suggest the nearest one
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const auto& s : kSubcommands) names.emplace_back(s.name);
    const std::string a = argv[1];
    if (std::find(names.begin(), names.end(), a) == names.end()) {
      const std::string near = nearest(a, names);
      std::cerr << "nhtrack: unknown command '" << a << "'"
                << (near.empty() ? "" : "; did you mean '" + near + "'?") << "\n"
                << "run 'nhtrack --help' for the list of commands\n";
      return kExitBadInput;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ExtrasError& e) {
    const CLI::App* sub = app.get_subcommands().empty() ? &app : app.get_subcommands().front();
    std::string msg = e.what();
    for (int i = 2; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg.size() > 1 && arg[0] == '-') {
        const std::string near = suggest_option(sub, arg);
        bool known = false;
        for (const CLI::Option* o : sub->get_options())
          if (o->check_name(arg.substr(0, arg.find('=')))) known = true;
        if (!known) {
          msg = "unknown option '" + arg + "' for 'nhtrack " + sub->get_name() + "'";
          if (!near.empty()) msg += "; did you mean '" + near + "'?";
          break;
        }
      }
    }
    std::cerr << "nhtrack: " << msg << "\nrun 'nhtrack " << sub->get_name() << " --help' for its options\n";
    return kExitBadInput;
  } catch (const CLI::ParseError& e) {
    std::cerr << "nhtrack: " << e.what() << "\n";
    return kExitBadInput;
  }

  try {
    if (*run) return cmd_run(ra);
    if (*show) return cmd_show(show_scenario, show_sets, show_plant);
    if (*list) return cmd_list();
    if (*validate) return cmd_validate(validate_file);
    if (*compare) return cmd_compare(compare_dirs, compare_out, compare_no_figure);
    if (*sweep) return cmd_sweep(sa);
    if (*merge) return cmd_merge(merge_dirs, merge_out);
  } catch (const InvalidInput& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "nhtrack: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return kExitInternal;
}
