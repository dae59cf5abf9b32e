// Parameter sweeps: many runs of one scenario with some fields drawn per run, on all cores,
// keeping only each run's summary.
//
// A vary spec is `KEY=DIST`, where KEY is a dotted numeric field of the scenario
// (e.g. robot.mass_kg), or one entry KEY[i] (from 0) of a list-valued one (e.g.
// reference.goal[2]), and DIST is one of
//   uniform(LO, HI)   LO + (HI - LO) U,  U ~ U[0, 1)
//   rel(F)            base (1 + F (2U - 1)), i.e. uniform within +/- F of the base value;
//                     F may be written as a percentage: rel(50%)
//   normal(MEAN, SD)  MEAN + SD Z (Box-Muller)
//   grid(V1, V2, ...) listed values. With several grid specs, run i takes the combination
//                     i mod G (mixed radix over the grid specs in order, first spec fastest),
//                     G = product of the grid sizes.
//
// Determinism: run i draws from a generator seeded with splitmix64(seed, i), in spec order, so
// a run's values and results do not depend on the thread count or on sharding.
// Sharding: shard K of M (1 <= K <= M) runs the indices i with i mod M == K - 1. merge_sweeps()
// combines the shards into the result of the unsharded sweep.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"

namespace nhtrack {

struct VarySpec {
  // seed(): a whole number in [0, 2^31) drawn per run (e.g. sensing.seed: a Monte Carlo over
  // noise in one command)
  enum class Kind { kUniform, kRelative, kNormal, kGrid, kSeed } kind = Kind::kUniform;
  std::string key;
  std::string text;  // as given
  double a = 0.0, b = 0.0;
  std::vector<double> values;  // grid
  double base = 0.0;           // the scenario's value (for rel)
};

// Parses "KEY=DIST" against a scenario (the key must name a numeric field). Throws
// InvalidInput with field "--vary" for a malformed spec, an unknown key or bad bounds.
VarySpec parse_vary(const std::string& text, const Scenario& base);

struct SweepOptions {
  long runs = 0;          // N (required unless every spec is a grid; then defaults to G)
  std::uint64_t seed = 0;
  int threads = 0;        // 0 = all cores
  int shard_index = 1;    // K
  int shard_count = 1;    // M
};

// What `nhtrack sweep` checks before it runs, shared with the Python module.
struct SweepPlan {
  std::vector<VarySpec> specs;
  SweepOptions options;               // runs, seed and threads set; one shard
  std::vector<std::string> warnings;  // e.g. rel(50) is +/-5000 %: rel(50%) is probably meant
};
// Parses the `KEY=DIST` texts against the base scenario. runs <= 0 means the grid size, which
// is allowed only when every spec is a grid; a seed is required when a spec draws random
// values. Throws InvalidInput naming --vary (none given, malformed, a key varied twice),
// --runs, --seed or --threads (< 0).
SweepPlan plan_sweep(const Scenario& base, const std::vector<std::string>& vary, long runs,
                     std::optional<std::uint64_t> seed, int threads);

// One run's drawn values and summary metrics (what goes into runs.csv).
struct SweepRow {
  long run = 0;
  std::uint64_t seed = 0;
  std::vector<double> values;  // in spec order
  std::string status;          // ok, diverged, step_limit, invalid_input
  std::string outcome;         // converged, not_converged, diverged; empty for invalid_input
  std::string warnings;        // warning codes separated by ';' (empty: none)
  std::string message;
  Summary summary;
};

struct SweepResult {
  std::vector<SweepRow> rows;  // sorted by run index
  double wall_time_s = 0.0;
  int threads = 1;
};

// A shard streams its runs (run_sweep_streamed: O(threads) rows in flight) and keeps, per run,
// only the metric values sweep.json's percentiles need (SweepStats: 16 doubles an ok run) and
// what the command's report plots (about 250 B a run in peak RSS in all; tests/merge_test.sh
// checks < 400 B), so one process runs at most kMaxShardRuns of them (< 1 GB); a bigger sweep is
// split in shards.
inline constexpr long kMaxShardRuns = 2000000;
// The number of runs in the shard, ceil((N - K + 1) / M). Throws InvalidInput naming --shard
// unless 1 <= K <= M <= N, and naming --runs when it exceeds kMaxShardRuns.
std::size_t sweep_shard_runs(const SweepOptions& opt);

struct SweepTiming {
  double wall_time_s = 0.0;  // the workers' time
  int threads = 1;
};
// Runs the sweep (sweep_shard_runs() first: nothing runs when it throws) and hands each run's
// row to on_row, on the calling thread, in run order, as soon as it and every earlier run of the
// shard have finished. Each run's drawn values come from (seed, run index) when a worker starts
// it; a worker starts run j only while j < (rows handed over) + 4 threads, so at most 4 rows
// per thread are held, whatever N. A run that throws is recorded as failed (status
// invalid_input, no metrics, the exception's message) and the sweep goes on; an exception from
// on_row stops the workers (after their current run) and is rethrown. progress(done, total) is
// called from the calling thread about every 100 ms.
SweepTiming run_sweep_streamed(const Scenario& base, const std::vector<VarySpec>& specs,
                               const SweepOptions& opt, const std::function<void(SweepRow&&)>& on_row,
                               const std::function<void(long, long)>& progress = {});

// run_sweep_streamed() keeping every row (O(N) memory: for tests and small sweeps).
SweepResult run_sweep(const Scenario& base, const std::vector<VarySpec>& specs,
                      const SweepOptions& opt,
                      const std::function<void(long, long)>& progress = {});

std::uint64_t run_seed(std::uint64_t seed, long run);

// The metric columns of runs.csv after the run, seed, varied values, status, outcome and
// warnings columns, in order, and their values for one run's summary. runs.csv writes these
// values with format_number(), which round-trips; a run rejected as invalid input has none.
std::vector<std::string> sweep_metric_names();
std::vector<double> sweep_metric_values(const Summary& s);

std::string sweep_runs_csv(const std::vector<VarySpec>& specs, const std::vector<SweepRow>& rows);
// runs.csv in pieces, for a streamed sweep: the header line and one row's line (each with its
// newline); sweep_runs_csv() is the header followed by the rows' lines.
std::string sweep_runs_csv_header(const std::vector<VarySpec>& specs);
std::string sweep_runs_csv_line(const SweepRow& row);
// runs.csv: run, seed, the varied values, status, outcome, warnings, the metrics, message.
// sweep.json: percentiles (p50, p90, p99, max) of the final error, peak torque and RMS error
// over the runs that reached their end, run counts by outcome (`outcomes`, with
// `invalid_input` for runs rejected as bad input), failures with their seeds,
// throughput_runs_per_s.
std::string sweep_json(const Scenario& base, const std::vector<VarySpec>& specs,
                       const SweepOptions& opt, const SweepResult& r);

// What sweep.json needs of a streamed sweep's rows, added one at a time: each ok run's metric
// values as runs.csv writes them (16 doubles), the failed runs' messages and the outcome
// counts. json() is sweep_json() of the same rows.
class SweepStats {
 public:
  SweepStats();
  void reserve(std::size_t runs);  // the shard's run count, to avoid growing by doubling
  void add(const SweepRow& row);
  long runs() const { return runs_; }
  std::string json(const Scenario& base, const std::vector<VarySpec>& specs,
                   const SweepOptions& opt, const SweepTiming& timing) const;

 private:
  std::vector<std::vector<double>> columns_;
  struct Failure {
    long run;
    std::uint64_t seed;
    std::string status, message;
  };
  std::vector<Failure> failures_;
  std::map<std::string, long> outcomes_;
  long runs_ = 0;
};

// Merges shard directories (each with runs.csv and sweep.json). Writes the combined runs.csv
// and sweep.json text, identical to the unsharded sweep's except for the timing fields.
// Throws InvalidInput (with FILE:LINE:COL where a file is at fault) unless: every sweep.json
// parses and has scenario, seed, runs_requested (N), runs, vary and shard "K/M" with
// 1 <= K <= M <= N; the shards agree in scenario, seed, N, vary and M, and 1..M each appear
// once; each runs.csv has the header vary gives and rows of as many fields, as many as its
// sweep.json's runs; each row's run i is in 0..N-1 with i mod M = K - 1, its seed is
// run_seed(seed, i), its values and metrics are numbers (no metrics for invalid_input), its
// status and outcome are ones sweep writes; and the runs are 0..N-1, each exactly once.
// The outputs are assigned only when every check has passed.
void merge_sweeps(const std::vector<std::string>& dirs, std::string& runs_csv,
                  std::string& sweep_json_text);

}  // namespace nhtrack
