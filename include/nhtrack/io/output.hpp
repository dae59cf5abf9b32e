// Run outputs: trace.csv and summary.json, written atomically.
//
// Files are first written to a temporary name in the destination directory and renamed into
// place only when every file of the run has been written, so a failed run never leaves a
// partial or overwritten output behind.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "nhtrack/sim/simulator.hpp"

namespace nhtrack {

// CSV header with units, e.g. "t_s,x_m,y_m,...". p = number of estimated parameters.
// with_wheel_friction: Theta_hat[2], [3] are (c [N m], d [N m s]) (torque_controller.wheel_friction)
// internal_model_size q: tau_m_hat_0..2, and tau_m_hat_3 after them when q = 4
std::string trace_csv_header(int num_params, bool with_wheel_friction = false,
                             int internal_model_size = 3);
// with_believed: three more columns at the end, the pose the controller read
// (x_believed_m, y_believed_m, theta_believed_rad), for runs whose sensing is not truth
std::string trace_csv(const Trace& rows, int num_params, bool with_believed = false,
                      bool with_wheel_friction = false, int internal_model_size = 3);
// The same text written to os in chunks of about 64 kB (a long trace's text is never held
// whole in memory). The caller checks os.
// with_sd: after those, the estimates' standard deviations (TraceRow::theta_sd; inf where not
// excited), sd_M_hat_kg, sd_I_hat_kg_m2 and the friction ones, for the composite and
// least-squares estimators (Summary::identification.available)
void write_trace_csv(std::ostream& os, const Trace& rows, int num_params, bool with_believed = false,
                     bool with_wheel_friction = false, int internal_model_size = 3, bool with_sd = false);
// The values of one trace.csv row, in the header's order (theta_e wrapped to (-pi, pi],
// saturated as 1 or 0); out must hold trace_column_count(num_params, q) values.
constexpr int trace_column_count(int num_params, int internal_model_size = 3) {
  return 26 + num_params + (internal_model_size > 3 ? 1 : 0);
}
void trace_row_values(const TraceRow& r, int num_params, double* out, int internal_model_size = 3);

// summary.json (schema in README.md).
std::string summary_json(const Summary& s);

// A set of files committed together: write() stages each file under a temporary name,
// commit() renames them all into place, and the destructor removes whatever was not
// committed.
class AtomicFileSet {
 public:
  explicit AtomicFileSet(std::string dir);
  ~AtomicFileSet();
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;

  // Creates the directory on first use. Throws InvalidInput if it cannot be created or written.
  void write(const std::string& name, const std::string& content);
  // Stages an already-written temporary file (e.g. a figure made by gnuplot).
  std::string temp_path(const std::string& name);
  // Removes dir/name at commit (a file an earlier run left that this run does not produce).
  void remove_on_commit(const std::string& name);
  void commit();
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::vector<std::pair<std::string, std::string>> staged_;  // temp, final
  std::vector<std::string> stale_;
  bool committed_ = false;
};

// Checks, without creating anything, that `dir` exists or could be created (its nearest
// existing ancestor is a writable directory). Throws InvalidInput otherwise.
void ensure_writable_dir(const std::string& dir);

}  // namespace nhtrack
