// What `nhtrack sweep` shows beside runs.csv and sweep.json:
//   sweep.png    (gnuplot) a histogram of what each run's outcome was judged on, normalised:
//                  r = max(e_p / tol_p, e_h / tol_h)   (dimensionless)
//                with e_p [m] and e_h [rad] the largest position and heading errors over the
//                goal's judgement window and tol_p [m], tol_h [rad] the run's tolerances, so a
//                run converged when r <= 1 (a heading failure is never below the line), stacked
//                by outcome, and one scatter of r against each varied key; green converged,
//                orange not converged, red crosses at the top edge for runs that diverged; r = 1
//                dashed. The title states both tolerances and the window. The r axis is
//                logarithmic when r spans more than a factor of 20 (bins equal in log10); the
//                count axis has integer ticks; the legends sit below the panels.
//   report.html  one self-contained page: the command, the run counts by outcome, the
//                percentile table of sweep.json, sweep.png inline (base64), and the runs that
//                did not converge (diverged, rejected, not converged; the 100 worst), each with
//                its seed, drawn values and the one `nhtrack run` command that re-runs it.
// A re-run command is `nhtrack run SCENARIO [--plant P] [--set KEY=VALUE]... ` with the
// sweep's own --set and --plant first, then the run's drawn values exactly as runs.csv has
// them (shortest round-trip decimal), shell-quoted where needed.
#pragma once

#include <string>
#include <vector>

#include "nhtrack/sim/sweep.hpp"

namespace nhtrack::cli {

struct SweepReportInput {
  std::string scenario_arg;          // as the user typed it (built-in name or path)
  std::vector<std::string> sets;     // the sweep's --set
  std::string plant;                 // the sweep's --plant ("" = none)
  std::string command;               // the sweep command, for the page's header
  const std::vector<VarySpec>* specs = nullptr;
  const SweepResult* result = nullptr;
  std::string sweep_json;            // sweep.json text
  double position_tolerance_m = 0.0; // the base scenario's goal
  double heading_tolerance_rad = 0.0;
  double window_s = 0.0;             // the judgement window
};

// The command that re-runs one row of the sweep.
std::string rerun_command(const SweepReportInput& in, const SweepRow& row);

// The gnuplot script render_sweep_png() runs.
std::string sweep_png_script(const SweepReportInput& in, const std::string& png_path);

// Renders sweep.png to png_path with gnuplot. Returns "" on success, else gnuplot's error.
std::string render_sweep_png(const SweepReportInput& in, const std::string& png_path);

// report.html; png_bytes is sweep.png's content ("" when there is none; `png_note` says why).
std::string sweep_report_html(const SweepReportInput& in, const std::string& png_bytes,
                              const std::string& png_note);

}  // namespace nhtrack::cli
