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

#include <cstdint>
#include <string>
#include <vector>

#include "nhtrack/sim/sweep.hpp"

namespace nhtrack::cli {

// What the report and the command's exit status need of a streamed sweep's rows, added one at a
// time in run order: per run that reached its end, its judged ratio r, final position error,
// outcome and drawn values (about 40 B + 8 B a varied key), counts, and only the 100 rows that
// report.html lists in full (the worst that did not converge) and the first 10 rejected runs.
struct SweepPoint {
  double ratio = 0.0;          // r (above), as runs.csv's digits give it
  double final_error_m = 0.0;  // as runs.csv has it
  std::uint8_t kind = 0;       // 0 converged, 1 not converged, 2 did not reach its end
};
class SweepDigest {
 public:
  SweepDigest(std::size_t n_specs, std::size_t runs) : n_specs_(n_specs) {
    points.reserve(runs);
    values.reserve(runs * n_specs);
  }
  void add(const SweepRow& row);
  // the rows report.html lists (at most 100, in its order) and how many did not converge
  const std::vector<SweepRow>& worst() const;
  long not_converged() const { return bad_; }
  std::vector<SweepPoint> points;  // the runs not rejected as bad input, in run order
  std::vector<double> values;      // their drawn values, n_specs a point
  long rows = 0, failed = 0, invalid = 0;
  std::vector<std::pair<long, std::uint64_t>> first_invalid;  // run, seed (at most 10)
  std::string first_invalid_message;
  bool any_diverged = false, any_not_converged = false, any_warning = false, any_collided = false;

 private:
  void trim() const;
  std::size_t n_specs_;
  long bad_ = 0;
  mutable std::vector<SweepRow> worst_;
  mutable std::size_t sorted_ = 0;  // worst_ is in report order and trimmed up to here
};

struct SweepReportInput {
  std::string scenario_arg;          // as the user typed it (built-in name or path)
  std::vector<std::string> sets;     // the sweep's --set
  std::string plant;                 // the sweep's --plant ("" = none)
  std::string command;               // the sweep command, for the page's header
  const std::vector<VarySpec>* specs = nullptr;
  const SweepDigest* digest = nullptr;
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
