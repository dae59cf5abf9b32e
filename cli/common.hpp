// Shared by the subcommands of the nhtrack command: exit codes, number formatting, and
// scenario loading with --set and --plant.
//
// Exit codes (README "Exit codes"):
//   0 success; 1 internal error; 2 bad input (scenario, flag, file, directory);
//   3 the run did not reach its end (diverged numerically, or the step budget ran out);
//   4 with --strict: the run did not converge (outcome not_converged);
//   5 with --strict: the run converged but raised a warning;
//   6 with --strict: the footprint met an obstacle (outcome collided).
#pragma once

#include <string>
#include <vector>

#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"

namespace nhtrack::cli {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitDiverged = 3;
constexpr int kExitNotConverged = 4;
constexpr int kExitWarning = 5;
constexpr int kExitCollided = 6;

// printf("%.*g")
std::string fmt(double v, int prec = 4);

// The path of an executable `name` on PATH, or "" if there is none.
std::string find_on_path(const std::string& name);

// The scenario with --set overrides and --plant (ideal | mujoco | mujoco:PATH.xml) applied.
// A MuJoCo plant on a scenario without a control rate runs at 1000 Hz; the note saying so
// is printed only once the scenario has loaded without error.
Scenario load_with_plant(const std::string& scenario, const std::vector<std::string>& sets,
                         const std::string& plant);

// The exit code of a finished run: 3 if it did not reach its end; with strict, 4 if it did
// not converge and 5 if it raised a warning; else 0.
int run_exit_code(const Summary& s, bool strict);

struct RunArgs {
  std::string scenario;
  std::string out;
  std::vector<std::string> sets;
  std::string plant;
  bool no_figure = false;
  bool no_replay = false;
  bool strict = false;
};
int cmd_run(const RunArgs& a);
int cmd_show(const std::string& scenario, const std::vector<std::string>& sets,
             const std::string& plant);
int cmd_validate(const std::string& scenario);
int cmd_list();
struct ReferenceArgs {
  std::string scenario;
  std::string out;
  std::vector<std::string> sets;
  bool no_figure = false;
};
int cmd_reference(const ReferenceArgs& a);
int cmd_compare(const std::vector<std::string>& dirs, const std::string& out_dir, bool no_figure);

// nhtrack animate (cmd_animate.cpp)
struct AnimateArgs {
  std::string run_dir;
  std::string out;            // FILE.mp4 or FILE.gif
  int fps = 30;               // video frames per second
  double speed = 1.0;         // simulated seconds per video second
  std::string size = "1280x720";
};
int cmd_animate(const AnimateArgs& a);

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
  bool strict = false;
};
int cmd_sweep(const SweepArgs& a);
int cmd_merge(const std::vector<std::string>& dirs, const std::string& out);

// nhtrack identify (cmd_identify.cpp)
struct IdentifyArgs {
  std::string input;  // a run directory (its trace.csv) or a CSV file
  std::vector<std::string> sets;
  std::string out;    // default: the CSV's directory
};
int cmd_identify(const IdentifyArgs& a);

}  // namespace nhtrack::cli
