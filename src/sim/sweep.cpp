#include "nhtrack/sim/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "../core/splitmix64.hpp"
#include "nhtrack/core/error.hpp"
#include "sweep_internal.hpp"

namespace nhtrack {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

[[noreturn]] void bad_vary(const std::string& text, const std::string& rule) {
  throw InvalidInput("--vary", text, rule);
}

double number_arg(const std::string& spec, const std::string& arg, bool allow_percent = false) {
  std::string a = trim(arg);
  double scale = 1.0;
  if (allow_percent && !a.empty() && a.back() == '%') {
    a.pop_back();
    scale = 0.01;
  }
  char* end = nullptr;
  const double v = std::strtod(a.c_str(), &end);
  if (a.empty() || !end || *end != '\0' || !std::isfinite(v))
    bad_vary(spec, "argument '" + trim(arg) + "' is not a finite number");
  return v * scale;
}

using detail::splitmix64;

// small deterministic generator (splitmix64 stream), uniform in [0, 1)
struct Draw {
  std::uint64_t state;
  double uniform() {
    state = splitmix64(state);
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  }
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
};

long grid_size(const std::vector<VarySpec>& specs) {
  long g = 1;
  for (const auto& s : specs)
    if (s.kind == VarySpec::Kind::kGrid) g *= static_cast<long>(s.values.size());
  return g;
}


std::vector<double> draw_values(const std::vector<VarySpec>& specs, std::uint64_t seed, long run) {
  Draw d{seed};
  std::vector<double> out;
  out.reserve(specs.size());
  long rest = run % grid_size(specs);
  for (const auto& s : specs) {
    switch (s.kind) {
      case VarySpec::Kind::kUniform:
        out.push_back(s.a + (s.b - s.a) * d.uniform());
        break;
      case VarySpec::Kind::kRelative:
        out.push_back(s.base * (1.0 + s.a * (2.0 * d.uniform() - 1.0)));
        break;
      case VarySpec::Kind::kNormal:
        out.push_back(s.a + s.b * d.normal());
        break;
      case VarySpec::Kind::kSeed:
        out.push_back(std::floor(d.uniform() * 2147483648.0));
        break;
      case VarySpec::Kind::kGrid: {
        const long n = static_cast<long>(s.values.size());
        out.push_back(s.values[static_cast<std::size_t>(rest % n)]);
        rest /= n;
        break;
      }
    }
  }
  return out;
}

// metrics that go into runs.csv and whose percentiles go into sweep.json
struct Metric {
  const char* name;
  double (*get)(const Summary&);
};
const Metric kMetrics[] = {
    {"final_abs_x_e_m", [](const Summary& s) { return std::abs(s.final_error.x_e); }},
    {"final_abs_y_e_m", [](const Summary& s) { return std::abs(s.final_error.y_e); }},
    {"final_abs_theta_e_rad", [](const Summary& s) { return std::abs(s.final_error.theta_e); }},
    {"final_position_error_m",
     [](const Summary& s) { return std::hypot(s.final_error.x_e, s.final_error.y_e); }},
    {"max_abs_y_e_last_5s_m", [](const Summary& s) { return s.max_abs_error_last_5s.y_e; }},
    {"rms_x_e_m", [](const Summary& s) { return s.rms_error.x_e; }},
    {"rms_y_e_m", [](const Summary& s) { return s.rms_error.y_e; }},
    {"rms_theta_e_rad", [](const Summary& s) { return s.rms_error.theta_e; }},
    {"peak_abs_tau_bar_1_n", [](const Summary& s) { return s.peak_abs_tau_bar(0); }},
    {"peak_abs_tau_bar_2_n_m", [](const Summary& s) { return s.peak_abs_tau_bar(1); }},
    {"peak_abs_wheel_torque_n_m",
     [](const Summary& s) {
       return std::max(s.peak_abs_wheel_torque.right_n_m, s.peak_abs_wheel_torque.left_n_m);
     }},
    {"final_M_hat_kg", [](const Summary& s) { return s.final_theta_hat(0); }},
    {"final_I_hat_kg_m2", [](const Summary& s) { return s.final_theta_hat(1); }},
    // over the goal's judgement window (GoalSpec): what the outcome was judged on
    {"window_max_position_error_m", [](const Summary& s) { return s.convergence.max_position_error_m; }},
    {"window_max_heading_error_rad", [](const Summary& s) { return s.convergence.max_heading_error_rad; }},
    {"saturated_fraction", [](const Summary& s) { return s.saturated_fraction; }},
};
constexpr std::size_t kNumMetrics = sizeof(kMetrics) / sizeof(kMetrics[0]);

std::string csv_escape(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

// nearest-rank percentile of sorted values
double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const double rank = std::ceil(p / 100.0 * static_cast<double>(sorted.size()));
  const std::size_t i = static_cast<std::size_t>(std::max(1.0, rank)) - 1;
  return sorted[std::min(i, sorted.size() - 1)];
}

// printf("%.4g"), as the command prints numbers in messages
std::string fmt4(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// a run that threw something other than InvalidInput: failed, with the message, no metrics
SweepRow failed_row(const SweepRow& row, const std::string& message) {
  SweepRow r;
  r.run = row.run;
  r.seed = row.seed;
  r.values = row.values;
  r.status = "invalid_input";
  r.message = message;
  return r;
}

}  // namespace

// the common part of sweep.json, from metric columns of the ok runs and the failures
nlohmann::json sweep_stats_json(const std::vector<std::vector<double>>& columns, long total,
                                const std::vector<SweepFailure>& failures,
                                const std::map<std::string, long>& outcomes) {
  nlohmann::json j;
  j["runs"] = total;
  nlohmann::json oc;
  for (const char* k : {"converged", "not_converged", "collided", "diverged", "invalid_input"}) {
    const auto it = outcomes.find(k);
    oc[k] = it == outcomes.end() ? 0L : it->second;
  }
  j["outcomes"] = oc;
  j["ok_runs"] = total - static_cast<long>(failures.size());
  nlohmann::json pc;
  for (std::size_t m = 0; m < kNumMetrics; ++m) {
    std::vector<double> v = columns[m];
    std::sort(v.begin(), v.end());
    pc[kMetrics[m].name] = {{"p50", percentile(v, 50)},
                            {"p90", percentile(v, 90)},
                            {"p99", percentile(v, 99)},
                            {"max", v.empty() ? 0.0 : v.back()}};
  }
  j["percentiles"] = pc;
  nlohmann::json f = nlohmann::json::array();
  for (const auto& x : failures)
    f.push_back({{"run", x.run}, {"seed", x.seed}, {"status", x.status}, {"message", x.message}});
  j["failures"] = f;
  return j;
}

nlohmann::json sweep_header_json(const std::string& scenario, std::uint64_t seed, long runs,
                                 const std::vector<std::string>& varies) {
  return {{"scenario", scenario}, {"seed", seed}, {"runs_requested", runs}, {"vary", varies}};
}

std::vector<std::string> sweep_metric_names() {
  std::vector<std::string> n;
  for (const auto& m : kMetrics) n.emplace_back(m.name);
  return n;
}

std::vector<double> sweep_metric_values(const Summary& s) {
  std::vector<double> v;
  for (const auto& m : kMetrics) v.push_back(m.get(s));
  return v;
}

SweepPlan plan_sweep(const Scenario& base, const std::vector<std::string>& vary, long runs,
                     std::optional<std::uint64_t> seed, int threads) {
  if (vary.empty())
    throw InvalidInput("--vary", "(missing)",
                       "a sweep needs at least one --vary KEY=DIST (e.g. --vary "
                       "'robot.mass_kg=rel(20%)'); without one every run is the same");
  SweepPlan plan;
  auto& specs = plan.specs;
  for (const auto& v : vary) {
    specs.push_back(parse_vary(v, base));
    for (std::size_t i = 0; i + 1 < specs.size(); ++i)
      if (specs[i].key == specs.back().key)
        throw InvalidInput("--vary", v, "varies " + specs.back().key + " a second time (first: " +
                                            specs[i].text + ")");
  }
  SweepOptions& opt = plan.options;
  opt.seed = seed.value_or(0);
  opt.threads = threads;
  const bool all_grid = std::all_of(specs.begin(), specs.end(), [](const VarySpec& s) {
    return s.kind == VarySpec::Kind::kGrid;
  });
  opt.runs = runs > 0 ? runs : (all_grid ? grid_size(specs) : 0);
  if (opt.runs <= 0)
    throw InvalidInput("--runs", std::to_string(runs),
                       "must be > 0 (it may be omitted only when every --vary is a grid)");
  if (!all_grid && !seed)
    throw InvalidInput("--seed", "(missing)", "is required when a --vary draws random values");
  if (threads < 0)
    throw InvalidInput("--threads", std::to_string(threads), "must be >= 0 (0 = all cores)");
  // rel(50) is +/-5000 %: almost surely meant rel(50%)
  for (const auto& s : specs)
    if (s.kind == VarySpec::Kind::kRelative && s.a >= 1.0)
      plan.warnings.push_back("--vary " + s.text + ": F = " + fmt4(s.a) +
                              " varies the value by +/-" + fmt4(100 * s.a) +
                              " %; did you mean rel(" + fmt4(s.a) + "%)?");
  return plan;
}

std::uint64_t run_seed(std::uint64_t seed, long run) {
  return splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(run) + 0x632BE59BD9B4E019ull));
}

VarySpec parse_vary(const std::string& text, const Scenario& base) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    bad_vary(text, "must have the form KEY=DIST, e.g. robot.mass_kg=rel(50%)");
  VarySpec s;
  s.text = text;
  s.key = trim(text.substr(0, eq));
  const std::string dist = trim(text.substr(eq + 1));
  const auto open = dist.find('(');
  if (open == std::string::npos || dist.back() != ')')
    bad_vary(text, "distribution must be uniform(LO, HI), rel(F), normal(MEAN, SD), grid(V1, ...) or seed()");
  const std::string name = trim(dist.substr(0, open));
  std::vector<std::string> args;
  {
    std::stringstream ss(dist.substr(open + 1, dist.size() - open - 2));
    std::string a;
    while (std::getline(ss, a, ',')) args.push_back(a);
  }
  if (name == "seed") {
    if (!(args.empty() || (args.size() == 1 && trim(args[0]).empty())))
      bad_vary(text, "seed() takes no arguments");
    s.kind = VarySpec::Kind::kSeed;
    return s;
  }
  try {
    s.base = scenario_number(base, s.key);
  } catch (const InvalidInput& e) {
    bad_vary(text, "key " + e.field() + ": " + e.rule());
  }
  auto need = [&](std::size_t n) {
    if (args.size() != n)
      bad_vary(text, name + " takes " + std::to_string(n) + " argument" + (n > 1 ? "s" : "") +
                         " (got " + std::to_string(args.size()) + ")");
  };
  if (name == "uniform") {
    need(2);
    s.kind = VarySpec::Kind::kUniform;
    s.a = number_arg(text, args[0]);
    s.b = number_arg(text, args[1]);
    if (!(s.a < s.b)) bad_vary(text, "uniform(LO, HI) needs LO < HI");
  } else if (name == "rel") {
    need(1);
    s.kind = VarySpec::Kind::kRelative;
    s.a = number_arg(text, args[0], true);
    if (!(s.a > 0.0)) bad_vary(text, "rel(F) needs F > 0");
  } else if (name == "normal") {
    need(2);
    s.kind = VarySpec::Kind::kNormal;
    s.a = number_arg(text, args[0]);
    s.b = number_arg(text, args[1]);
    if (!(s.b > 0.0)) bad_vary(text, "normal(MEAN, SD) needs SD > 0");
  } else if (name == "grid") {
    if (args.empty()) bad_vary(text, "grid(...) needs at least one value");
    s.kind = VarySpec::Kind::kGrid;
    for (const auto& a : args) s.values.push_back(number_arg(text, a));
  } else {
    std::string rule = "unknown distribution '" + name + "'";
    const std::vector<std::string> names = {"uniform", "rel", "normal", "grid", "seed"};
    const std::string near = nearest(name, names);
    if (!near.empty()) rule += " (did you mean '" + near + "'?)";
    bad_vary(text, rule + "; use uniform(LO, HI), rel(F), normal(MEAN, SD), grid(V1, ...) or seed()");
  }
  return s;
}

std::size_t sweep_shard_runs(const SweepOptions& opt) {
  const long m = opt.shard_count, k = opt.shard_index;
  if (m < 1 || k < 1 || k > m)
    throw InvalidInput("--shard", std::to_string(k) + "/" + std::to_string(m), "must be K/M with 1 <= K <= M");
  if (m > opt.runs)
    throw InvalidInput("--shard", std::to_string(k) + "/" + std::to_string(m),
                       "M must be <= --runs (" + std::to_string(opt.runs) + ") so that every shard has a run");
  const long n = (opt.runs - k) / m + 1;
  if (n > kMaxShardRuns)
    throw InvalidInput("--runs", std::to_string(opt.runs),
                       "one process keeps each run's metrics and plotted values (about 250 B a run), so a "
                       "shard may hold at most " +
                           std::to_string(kMaxShardRuns) + " runs; this one holds " + std::to_string(n) +
                           ": split the sweep with --shard K/M, M >= " +
                           std::to_string((opt.runs + kMaxShardRuns - 1) / kMaxShardRuns) +
                           " (scripts/sweep_shards.sh, scripts/sweep_slurm.sbatch)");
  return static_cast<std::size_t>(n);
}

// one run: its drawn values from (seed, run index), then the simulation
namespace {
SweepRow sweep_one(const Scenario& base, const std::vector<VarySpec>& specs, std::uint64_t seed,
                   long run) {
  SweepRow row;
  row.run = run;
  row.seed = run_seed(seed, row.run);
  row.values = draw_values(specs, row.seed, row.run);
  try {
    Scenario sc = base;
    std::vector<Override> ov;
    for (std::size_t j = 0; j < specs.size(); ++j)
      ov.push_back({specs[j].key, format_number(row.values[j])});
    apply_overrides(sc, ov);
    row.summary = simulate(sc, {false}).summary;
    row.status = to_string(row.summary.status);
    row.outcome = to_string(row.summary.outcome);
    for (const auto& w : row.summary.warnings)
      row.warnings += (row.warnings.empty() ? "" : ";") + w.code;
    row.message = row.summary.message;
  } catch (const InvalidInput& e) {
    row.status = "invalid_input";
    row.message = e.what();
    row.summary = Summary{};
  } catch (const std::bad_alloc&) {
    // one run's failure is that run's, not the sweep's
    row = failed_row(row, "the run failed: out of memory (std::bad_alloc)");
  } catch (const std::exception& e) {
    row = failed_row(row, std::string("the run failed: ") + e.what());
  } catch (...) {
    row = failed_row(row, "the run failed: unknown exception");
  }
  return row;
}
}  // namespace

SweepTiming run_sweep_streamed(const Scenario& base, const std::vector<VarySpec>& specs,
                               const SweepOptions& opt, const std::function<void(SweepRow&&)>& on_row,
                               const std::function<void(long, long)>& progress) {
  // this shard's run indices are K - 1 + M j, j < n
  const std::size_t n = sweep_shard_runs(opt);
  const auto run_of = [&](std::size_t j) {
    return static_cast<long>(opt.shard_index - 1) + static_cast<long>(j) * opt.shard_count;
  };
  SweepTiming timing;
  int threads = opt.threads > 0 ? opt.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, std::min<int>(threads, static_cast<int>(std::max<std::size_t>(1, n))));
  timing.threads = threads;
  const std::size_t window = 4 * static_cast<std::size_t>(threads);
  // shared state: next run to start, rows finished but not yet handed over, rows handed over
  std::mutex mu;
  std::condition_variable work_cv, main_cv;
  std::size_t next = 0, handed = 0;
  long done = 0;
  bool stop = false;
  std::map<std::size_t, SweepRow> ready;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::chrono::steady_clock::time_point> finished(static_cast<std::size_t>(threads), t0);
  auto worker = [&](int id) {
    for (;;) {
      std::size_t k;
      {
        std::unique_lock<std::mutex> lock(mu);
        work_cv.wait(lock, [&] { return stop || next >= n || next < handed + window; });
        if (stop || next >= n) break;
        k = next++;
      }
      SweepRow row = sweep_one(base, specs, opt.seed, run_of(k));
      {
        std::lock_guard<std::mutex> lock(mu);
        ready.emplace(k, std::move(row));
        ++done;
      }
      main_cv.notify_one();
    }
    finished[static_cast<std::size_t>(id)] = std::chrono::steady_clock::now();
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back(worker, i);
  // hand the rows over in run order; report progress between
  std::exception_ptr failure;
  try {
    auto last = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lock(mu);
    while (handed < n) {
      main_cv.wait_for(lock, std::chrono::milliseconds(100),
                       [&] { return !ready.empty() && ready.begin()->first == handed; });
      while (!ready.empty() && ready.begin()->first == handed) {
        SweepRow row = std::move(ready.begin()->second);
        ready.erase(ready.begin());
        lock.unlock();
        on_row(std::move(row));
        lock.lock();
        ++handed;
        work_cv.notify_all();
      }
      const auto now = std::chrono::steady_clock::now();
      if (progress && now - last >= std::chrono::milliseconds(100)) {
        const long d = done;
        lock.unlock();
        progress(d, static_cast<long>(n));
        lock.lock();
        last = now;
      }
    }
  } catch (...) {
    failure = std::current_exception();
    std::lock_guard<std::mutex> lock(mu);
    stop = true;
  }
  work_cv.notify_all();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  if (progress) progress(static_cast<long>(n), static_cast<long>(n));
  // the workers' time, not the hand-over's
  timing.wall_time_s =
      std::chrono::duration<double>(*std::max_element(finished.begin(), finished.end()) - t0)
          .count();
  return timing;
}

SweepResult run_sweep(const Scenario& base, const std::vector<VarySpec>& specs,
                      const SweepOptions& opt, const std::function<void(long, long)>& progress) {
  SweepResult res;
  const SweepTiming t = run_sweep_streamed(
      base, specs, opt, [&](SweepRow&& row) { res.rows.push_back(std::move(row)); }, progress);
  res.wall_time_s = t.wall_time_s;
  res.threads = t.threads;
  return res;
}

std::string sweep_runs_csv_header(const std::vector<VarySpec>& specs) {
  std::string out = "run,seed";
  for (const auto& s : specs) out += "," + s.key;
  out += ",status,outcome,warnings";
  for (const auto& m : kMetrics) out += std::string(",") + m.name;
  return out + ",message\n";
}

std::string sweep_runs_csv_line(const SweepRow& r) {
  std::string out = std::to_string(r.run) + "," + std::to_string(r.seed);
  for (double v : r.values) out += "," + format_number(v);
  out += "," + r.status + "," + r.outcome + "," + r.warnings;
  // a run rejected as invalid input has no metrics (empty fields, not zeros)
  for (const auto& m : kMetrics)
    out += r.status == "invalid_input" ? std::string(",") : "," + format_number(m.get(r.summary));
  return out + "," + csv_escape(r.message) + "\n";
}

std::string sweep_runs_csv(const std::vector<VarySpec>& specs, const std::vector<SweepRow>& rows) {
  std::string out = sweep_runs_csv_header(specs);
  for (const auto& r : rows) out += sweep_runs_csv_line(r);
  return out;
}

SweepStats::SweepStats() : columns_(kNumMetrics) {}

void SweepStats::reserve(std::size_t runs) {
  for (auto& c : columns_) c.reserve(runs);
}

void SweepStats::add(const SweepRow& row) {
  ++runs_;
  ++outcomes_[row.status == "invalid_input" ? row.status : row.outcome];
  if (row.status != "ok") {
    failures_.push_back({row.run, row.seed, row.status, row.message});
    return;
  }
  // through the csv text, so that merged shards give bit-identical statistics
  for (std::size_t m = 0; m < kNumMetrics; ++m)
    columns_[m].push_back(std::stod(format_number(kMetrics[m].get(row.summary))));
}

std::string SweepStats::json(const Scenario& base, const std::vector<VarySpec>& specs,
                             const SweepOptions& opt, const SweepTiming& timing) const {
  std::vector<SweepFailure> failures;
  for (const auto& f : failures_) failures.push_back({f.run, f.seed, f.status, f.message});
  std::vector<std::string> varies;
  for (const auto& s : specs) varies.push_back(s.text);
  nlohmann::json j = sweep_header_json(base.name, opt.seed, opt.runs, varies);
  j.update(sweep_stats_json(columns_, runs_, failures, outcomes_));
  j["shard"] = std::to_string(opt.shard_index) + "/" + std::to_string(opt.shard_count);
  j["threads"] = timing.threads;
  j["wall_time_s"] = timing.wall_time_s;
  j["throughput_runs_per_s"] =
      timing.wall_time_s > 0 ? static_cast<double>(runs_) / timing.wall_time_s : 0.0;
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string sweep_json(const Scenario& base, const std::vector<VarySpec>& specs,
                       const SweepOptions& opt, const SweepResult& r) {
  SweepStats stats;
  for (const auto& row : r.rows) stats.add(row);
  return stats.json(base, specs, opt, {r.wall_time_s, r.threads});
}

}  // namespace nhtrack
