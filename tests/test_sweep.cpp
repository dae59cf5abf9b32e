#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "nhtrack/core/error.hpp"
#include "nhtrack/sim/sweep.hpp"
#include "test_util.hpp"

using namespace nhtrack;
namespace fs = std::filesystem;

namespace {

Scenario short_circle() {
  Scenario sc = test::builtin("circle");
  sc.duration_s = 3.0;
  return sc;
}

std::vector<VarySpec> specs(const Scenario& sc) {
  return {parse_vary("robot.mass_kg=rel(50%)", sc), parse_vary("robot.yaw_inertia_kg_m2=uniform(2.5, 7.5)", sc),
          parse_vary("velocity_controller.k1_per_s=grid(2, 4)", sc)};
}

std::string vary_error(const std::string& spec) {
  try {
    parse_vary(spec, short_circle());
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "(accepted)";
}

nlohmann::json without_timing(const std::string& text) {
  auto j = nlohmann::json::parse(text);
  for (const char* k : {"wall_time_s", "throughput_runs_per_s", "threads"}) j.erase(k);
  return j;
}

}  // namespace

TEST(Sweep, SameSeedSameRunsWhateverTheThreadCount) {
  const Scenario sc = short_circle();
  std::vector<VarySpec> v = {parse_vary("robot.mass_kg=rel(50%)", sc),
                             parse_vary("disturbance.amplitude=normal(1, 0.3)", sc)};
  SweepOptions o;
  o.runs = 24;
  o.seed = 7;
  o.threads = 1;
  const std::string one = sweep_runs_csv(v, run_sweep(sc, v, o).rows);
  o.threads = 2;
  const std::string two = sweep_runs_csv(v, run_sweep(sc, v, o).rows);
  o.threads = 5;
  const std::string five = sweep_runs_csv(v, run_sweep(sc, v, o).rows);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, five);
  o.seed = 8;
  EXPECT_NE(one, sweep_runs_csv(v, run_sweep(sc, v, o).rows));
}

TEST(Sweep, DrawsStayWithinTheirDistributionsAndGridCycles) {
  const Scenario sc = short_circle();
  std::vector<VarySpec> v = {parse_vary("robot.mass_kg=rel(50%)", sc),
                             parse_vary("robot.yaw_inertia_kg_m2=grid(2, 4, 6)", sc)};
  SweepOptions o;
  o.runs = 30;
  o.seed = 3;
  const SweepResult r = run_sweep(sc, v, o);
  ASSERT_EQ(r.rows.size(), 30u);
  double lo = 1e9, hi = -1e9;
  for (const auto& row : r.rows) {
    EXPECT_EQ(row.status, "ok") << row.message;
    lo = std::min(lo, row.values[0]);
    hi = std::max(hi, row.values[0]);
    EXPECT_GE(row.values[0], 5.0);
    EXPECT_LE(row.values[0], 15.0);
    EXPECT_DOUBLE_EQ(row.values[1], 2.0 + 2.0 * static_cast<double>(row.run % 3));
  }
  EXPECT_LT(lo, 7.0);  // the draws spread over the range
  EXPECT_GT(hi, 13.0);
}

TEST(Sweep, ShardsMergeIntoTheUnshardedResult) {
  const Scenario sc = short_circle();
  const auto v = specs(sc);
  SweepOptions o;
  o.runs = 17;
  o.seed = 11;
  const SweepResult full = run_sweep(sc, v, o);
  const std::string full_csv = sweep_runs_csv(v, full.rows);
  const std::string full_json = sweep_json(sc, v, o, full);
  const fs::path dir = fs::temp_directory_path() / ("nhtrack_shards_" + std::to_string(::getpid()));
  std::vector<std::string> dirs;
  for (int k = 1; k <= 3; ++k) {
    SweepOptions s = o;
    s.shard_index = k;
    s.shard_count = 3;
    const SweepResult part = run_sweep(sc, v, s);
    const fs::path d = dir / ("shard" + std::to_string(k));
    fs::create_directories(d);
    std::ofstream(d / "runs.csv") << sweep_runs_csv(v, part.rows);
    std::ofstream(d / "sweep.json") << sweep_json(sc, v, s, part);
    dirs.push_back(d.string());
  }
  std::string csv, js;
  merge_sweeps({dirs[2], dirs[0], dirs[1]}, csv, js);
  EXPECT_EQ(csv, full_csv);
  EXPECT_EQ(without_timing(js), without_timing(full_json));
  // a missing or repeated shard is an error
  try {
    merge_sweeps({dirs[0], dirs[1]}, csv, js);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "merge: 3/3: shard is missing");
  }
  EXPECT_THROW(merge_sweeps({dirs[0], dirs[0], dirs[1]}, csv, js), InvalidInput);
  fs::remove_all(dir);
}

TEST(Sweep, ARunThatThrowsIsAFailedRowAndTheSweepGoesOn) {
  // a goal 1e9 m away: the speed profile throws std::invalid_argument (the process aborted)
  const Scenario sc = test::builtin("park_parallel");
  SweepOptions o;
  o.runs = 2;
  o.threads = 2;
  const SweepResult r = run_sweep(sc, {parse_vary("reference.goal[0]=grid(1.5, 1e9)", sc)}, o);
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[0].status, "ok");
  EXPECT_EQ(r.rows[1].status, "invalid_input");
  EXPECT_FALSE(r.rows[1].message.empty());
  EXPECT_EQ(r.rows[1].outcome, "");
}

TEST(Sweep, ShardSizeIsBoundedBeforeAnythingRuns) {
  SweepOptions o;
  o.runs = 7;
  o.shard_index = 1;
  o.shard_count = 3;
  EXPECT_EQ(sweep_shard_runs(o), 3u);  // runs 0, 3, 6
  o.shard_index = 3;
  EXPECT_EQ(sweep_shard_runs(o), 2u);  // runs 2, 5
  o.shard_count = 8;                   // more shards than runs
  EXPECT_THROW(sweep_shard_runs(o), InvalidInput);
  o.runs = 1000000000;
  o.shard_index = 1;
  o.shard_count = 1;
  try {
    run_sweep(short_circle(), specs(short_circle()), o);  // would keep 1e9 rows
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "--runs");
  }
  o.shard_count = 1000000000 / kMaxShardRuns;
  EXPECT_EQ(sweep_shard_runs(o), static_cast<std::size_t>(kMaxShardRuns));
}

TEST(Sweep, FailuresAreListedWithTheirSeeds) {
  const Scenario sc = short_circle();
  // a mass drawn below zero is invalid input for that run, not for the sweep
  std::vector<VarySpec> v = {parse_vary("robot.mass_kg=uniform(-10, 10)", sc)};
  SweepOptions o;
  o.runs = 20;
  o.seed = 5;
  const SweepResult r = run_sweep(sc, v, o);
  const auto j = nlohmann::json::parse(sweep_json(sc, v, o, r));
  int bad = 0;
  for (const auto& row : r.rows) bad += row.values[0] <= 0.0;
  ASSERT_GT(bad, 0);
  EXPECT_EQ(j["failures"].size(), static_cast<std::size_t>(bad));
  EXPECT_EQ(j["failures"][0]["status"], "invalid_input");
  EXPECT_EQ(j["failures"][0]["seed"].get<std::uint64_t>(), run_seed(5, j["failures"][0]["run"].get<long>()));
  EXPECT_EQ(j["ok_runs"], 20 - bad);
}

TEST(Sweep, BadVarySpecsGetClearErrors) {
  EXPECT_EQ(vary_error("robot.mass_kg"),
            "--vary: robot.mass_kg: must have the form KEY=DIST, e.g. robot.mass_kg=rel(50%)");
  EXPECT_EQ(vary_error("robot.mas_kg=rel(50%)"),
            "--vary: robot.mas_kg=rel(50%): key robot.mas_kg: unknown key (did you mean 'mass_kg'?)");
  EXPECT_EQ(vary_error("reference.type=grid(1, 2)"),
            "--vary: reference.type=grid(1, 2): key reference.type: is not a numeric field (only "
            "scalar numbers can be varied)");
  EXPECT_EQ(vary_error("robot.mass_kg=unifrom(1, 2)"),
            "--vary: robot.mass_kg=unifrom(1, 2): unknown distribution 'unifrom' (did you mean "
            "'uniform'?); use uniform(LO, HI), rel(F), normal(MEAN, SD), grid(V1, ...) or seed()");
  EXPECT_EQ(vary_error("robot.mass_kg=uniform(5, 1)"),
            "--vary: robot.mass_kg=uniform(5, 1): uniform(LO, HI) needs LO < HI");
  EXPECT_EQ(vary_error("robot.mass_kg=uniform(1)"),
            "--vary: robot.mass_kg=uniform(1): uniform takes 2 arguments (got 1)");
  EXPECT_EQ(vary_error("robot.mass_kg=rel(x)"),
            "--vary: robot.mass_kg=rel(x): argument 'x' is not a finite number");
  EXPECT_EQ(vary_error("robot.mass_kg=normal(10, 0)"),
            "--vary: robot.mass_kg=normal(10, 0): normal(MEAN, SD) needs SD > 0");
}

TEST(Sweep, StreamedRowsComeInRunOrderAsRunSweepHasThem) {
  const Scenario sc = short_circle();
  const std::vector<VarySpec> v = specs(sc);
  SweepOptions o;
  o.runs = 23;
  o.seed = 11;
  o.threads = 3;
  o.shard_index = 2;
  o.shard_count = 3;
  std::string csv = sweep_runs_csv_header(v);
  std::vector<long> order;
  SweepStats stats;
  const SweepTiming t = run_sweep_streamed(sc, v, o, [&](SweepRow&& row) {
    order.push_back(row.run);
    csv += sweep_runs_csv_line(row);
    stats.add(row);
  });
  EXPECT_EQ(order, (std::vector<long>{1, 4, 7, 10, 13, 16, 19, 22}));
  o.threads = 1;
  const SweepResult kept = run_sweep(sc, v, o);
  EXPECT_EQ(csv, sweep_runs_csv(v, kept.rows));
  EXPECT_EQ(without_timing(stats.json(sc, v, o, t)), without_timing(sweep_json(sc, v, o, kept)));
}

TEST(Sweep, AnExceptionFromTheRowSinkStopsTheSweep) {
  const Scenario sc = short_circle();
  SweepOptions o;
  o.runs = 200;
  o.seed = 1;
  o.threads = 2;
  long rows = 0;
  EXPECT_THROW(run_sweep_streamed(sc, specs(sc), o,
                                  [&](SweepRow&&) {
                                    if (++rows == 3) throw InvalidInput("--out", "x", "cannot write runs.csv");
                                  }),
               InvalidInput);
  EXPECT_EQ(rows, 3);
}
