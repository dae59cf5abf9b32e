// nhtrack: a thin command-line layer over the library. Argument parsing and dispatch; the
// subcommands are in cmd_*.cpp, the exit codes in common.hpp.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "common.hpp"
#include "replay_html.hpp"
#include "nhtrack/core/error.hpp"

using namespace nhtrack;
using namespace nhtrack::cli;

namespace {

struct Subcommand {
  const char* name;
  const char* description;
};

const Subcommand kSubcommands[] = {
    {"run", "simulate a scenario; write trace.csv, summary.json, the paper's figure and replay.html"},
    {"show", "print the effective scenario (defaults, then file, then --set) as YAML"},
    {"list", "list the built-in scenarios, references and controllers"},
    {"validate", "check a scenario (built-in name or file) without running it"},
    {"reference", "sample the scenario's reference without simulating; write reference.csv and a figure"},
    {"compare", "overlay the paths, errors and torques of finished runs; print a Markdown table"},
    {"sweep", "run many variants of a scenario on all cores; write runs.csv, sweep.json and report.html"},
    {"merge", "combine sweep shards into the result of the unsharded sweep"},
    {"animate", "render a finished run to a video (MP4 or GIF) with ffmpeg"},
    {"identify", "fit mass, yaw inertia and wheel friction to a log; write identified.json and identified.yaml"},
    {"replay", "write the replay page of a finished run directory (e.g. one's own loop's, nhtrack.write_run)"},
};

const char* describe(const std::string& name) {
  for (const auto& s : kSubcommands)
    if (name == s.name) return s.description;
  return "";
}

void print_usage(std::ostream& os) {
  os << "usage: nhtrack SUBCOMMAND [OPTIONS]\nsubcommands:\n";
  for (const auto& s : kSubcommands) {
    std::string n = s.name;
    n.resize(10, ' ');
    os << "  " << n << s.description << "\n";
  }
  os << "run 'nhtrack --help' or 'nhtrack SUBCOMMAND --help' for the options\n";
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
  app.set_version_flag("--version", "nhtrack " NHTRACK_VERSION_STRING);

  if (argc < 2) {
    std::cerr << "nhtrack: a subcommand is required\n";
    print_usage(std::cerr);
    return kExitBadInput;
  }

  RunArgs ra;
  auto* run = app.add_subcommand("run", describe("run"));
  run->add_option("scenario", ra.scenario, "built-in name (see nhtrack list) or YAML path")
      ->required();
  run->add_option("--out", ra.out, "output directory")->default_str("out/<scenario name>");
  run->add_option("--set", ra.sets, "override KEY=VALUE (dotted key, YAML value); repeatable");
  run->add_option("--plant", ra.plant, "ideal, mujoco (shipped models/diffdrive.xml) or mujoco:PATH.xml")
      ->default_str("the scenario's plant.type");
  run->add_flag("--no-figure", ra.no_figure, "skip the figure");
  run->add_flag("--no-replay", ra.no_replay, "skip replay.html");
  run->add_flag("--strict", ra.strict,
                "exit 4 if the run did not converge, 5 if it converged with a warning");

  std::string show_scenario;
  std::vector<std::string> show_sets;
  auto* show = app.add_subcommand("show", describe("show"));
  show->add_option("scenario", show_scenario, "built-in name or YAML path")->required();
  show->add_option("--set", show_sets, "override KEY=VALUE; repeatable");
  std::string show_plant;
  show->add_option("--plant", show_plant, "ideal, mujoco or mujoco:PATH.xml");

  auto* list = app.add_subcommand("list", describe("list"));

  std::string validate_scenario;
  auto* validate = app.add_subcommand("validate", describe("validate"));
  validate->add_option("scenario", validate_scenario, "built-in name or YAML path")->required();

  ReferenceArgs rfa;
  auto* reference = app.add_subcommand("reference", describe("reference"));
  reference->add_option("scenario", rfa.scenario, "built-in name or YAML path")->required();
  reference->add_option("--out", rfa.out, "output directory")->default_str("out/<scenario name>");
  reference->add_option("--set", rfa.sets, "override KEY=VALUE; repeatable");
  reference->add_flag("--no-figure", rfa.no_figure, "skip the figure");

  std::vector<std::string> compare_dirs;
  std::string compare_out = "out/compare";
  bool compare_no_figure = false;
  auto* compare = app.add_subcommand("compare", describe("compare"));
  compare->add_option("dirs", compare_dirs, "run directories (each with trace.csv, summary.json)")
      ->required()
      ->expected(1, -1);
  compare->add_option("--out", compare_out, "output directory for compare.md and the figure");
  compare->add_flag("--no-figure", compare_no_figure, "skip the figure");

  SweepArgs sa;
  auto* sweep = app.add_subcommand("sweep", describe("sweep"));
  sweep->add_option("scenario", sa.scenario, "built-in name or YAML path")->required();
  sweep->add_option("--runs", sa.runs, "number of runs N (default: the grid size when every --vary is a grid)");
  sweep->add_option("--seed", sa.seed, "seed S; run i draws from splitmix64(S, i)")
      ->each([&](const std::string& v) {
        // digits only: strtoull would wrap -1, clamp 2^64 and read 010 as octal
        if (v.empty() || v.size() > 20 || v.find_first_not_of("0123456789") != std::string::npos ||
            (v.size() == 20 && v > "18446744073709551615"))
          throw CLI::ValidationError(v + ": must be a whole number in 0..18446744073709551615");
        sa.seed_given = true;
      });
  sweep->add_option("--vary", sa.vary,
                    "KEY=uniform(LO,HI) | KEY=rel(F or F%) | KEY=normal(MEAN,SD) | KEY=grid(V1,...); repeatable");
  sweep->add_option("--set", sa.sets, "override KEY=VALUE for every run; repeatable");
  sweep->add_option("--threads", sa.threads, "worker threads (0 = all cores)");
  sweep->add_option("--plant", sa.plant, "ideal, mujoco or mujoco:PATH.xml");
  sweep->add_option("--shard", sa.shard, "run only shard K of M (K/M)");
  sweep->add_option("--out", sa.out, "output directory")->default_str("out/sweep-<scenario name>");
  sweep->add_flag("--strict", sa.strict,
                  "exit 3 if a run diverged, else 4 if one did not converge, else 5 if one warned");

  std::vector<std::string> merge_dirs;
  std::string merge_out = "out/merged";
  auto* merge = app.add_subcommand("merge", describe("merge"));
  merge->add_option("dirs", merge_dirs, "shard output directories")->required()->expected(1, -1);
  merge->add_option("--out", merge_out, "output directory");

  AnimateArgs aa;
  auto* animate = app.add_subcommand("animate", describe("animate"));
  animate->add_option("run_dir", aa.run_dir, "a finished run's directory (trace.csv, summary.json)")->required();
  animate->add_option("--out", aa.out, "the video: FILE.mp4 or FILE.gif")->required();
  animate->add_option("--fps", aa.fps, "video frames per second (1 to 120)");
  animate->add_option("--speed", aa.speed, "simulated seconds per video second");
  animate->add_option("--size", aa.size, "frame size WxH in pixels (even numbers)");

  std::string replay_dir, replay_out;
  auto* replay = app.add_subcommand("replay", describe("replay"));
  replay->add_option("run_dir", replay_dir, "a finished run's directory (trace.csv, summary.json)")->required();
  replay->add_option("--out", replay_out, "the page (default RUN_DIR/replay.html)");

  IdentifyArgs ia;
  auto* identify = app.add_subcommand("identify", describe("identify"));
  identify->add_option("input", ia.input, "a run directory (its trace.csv) or a log CSV")->required();
  identify->add_option("--set", ia.sets,
                       "robot.wheel_radius_m, robot.half_track_m or identify.* =VALUE; repeatable");
  identify->add_option("--out", ia.out, "output directory")->default_str("the log's directory");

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
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);  // the version on stdout, exit 0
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
    if (*validate) return cmd_validate(validate_scenario);
    if (*reference) return cmd_reference(rfa);
    if (*compare) return cmd_compare(compare_dirs, compare_out, compare_no_figure);
    if (*sweep) return cmd_sweep(sa);
    if (*merge) return cmd_merge(merge_dirs, merge_out);
    if (*animate) return cmd_animate(aa);
    if (*identify) return cmd_identify(ia);
    if (*replay) return cmd_replay(replay_dir, replay_out);
  } catch (const InvalidInput& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "nhtrack: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return kExitInternal;
}
