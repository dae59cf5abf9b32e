// nhtrack merge: shard directories back into the unsharded sweep, with every check that makes
// the result trustworthy (each run index exactly once, in the shard that claims it, with the
// seed the sweep's seed gives it; the shards of one sweep; well-formed files).
#include <algorithm>
#include <cmath>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "nhtrack/core/error.hpp"
#include "nhtrack/sim/sweep.hpp"
#include "sweep_internal.hpp"

namespace nhtrack {
namespace {

using nlohmann::json;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream b;
  b << in.rdbuf();
  return b.str();
}

// 1-based line and column of a byte offset
SourceLocation where_at(const std::string& file, const std::string& text, std::size_t byte) {
  SourceLocation w{file, 1, 1};
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') ++w.line, w.column = 1;
    else ++w.column;
  }
  return w;
}

// whole-string unsigned integer (digits only, no sign, no overflow)
bool parse_u64(const std::string& s, std::uint64_t& v) {
  if (s.empty() || s[0] < '0' || s[0] > '9') return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// a number as runs.csv writes it (format_number: shortest round trip, nan, inf, -inf)
bool parse_csv_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

struct Shard {
  std::string dir, json_path, csv_path;
  json j;
  std::string scenario;
  std::uint64_t seed = 0, runs_requested = 0, k = 0, m = 0, runs = 0;
  std::vector<std::string> vary;
  std::string header;
};

// sweep.json: parsed, with the keys merge needs present and of the right type
Shard read_json(const std::string& dir) {
  namespace fs = std::filesystem;
  Shard s;
  s.dir = dir;
  s.json_path = (fs::path(dir) / "sweep.json").string();
  s.csv_path = (fs::path(dir) / "runs.csv").string();
  if (!fs::is_regular_file(s.json_path))
    throw InvalidInput("merge", dir, "has no sweep.json (is it a sweep output directory?)");
  const std::string text = read_text(s.json_path);
  try {
    s.j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InvalidInput("sweep.json", text.empty() ? "(empty)" : "(not JSON)",
                       std::string("is not valid JSON: ") + e.what(),
                       where_at(s.json_path, text, e.byte > 0 ? e.byte - 1 : 0));
  } catch (const json::exception& e) {
    // a number out of double's range (0.8e41130831500088, found by fuzz_merge) and the like
    throw InvalidInput("sweep.json", "(not readable)", std::string("is not valid JSON: ") + e.what(),
                       SourceLocation{s.json_path, 0, 0});
  }
  const SourceLocation at{s.json_path, 0, 0};
  if (!s.j.is_object()) throw InvalidInput("sweep.json", s.j.dump(), "must be an object", at);
  auto need = [&](const char* key) -> const json& {
    if (!s.j.contains(key))
      throw InvalidInput(key, "(missing)", "is required (nhtrack sweep writes it)", at);
    return s.j.at(key);
  };
  auto need_u64 = [&](const char* key) {
    const json& v = need(key);
    if (!v.is_number_unsigned())
      throw InvalidInput(key, v.dump(), "must be a whole number >= 0", at);
    return v.get<std::uint64_t>();
  };
  const json& sc = need("scenario");
  if (!sc.is_string()) throw InvalidInput("scenario", sc.dump(), "must be a string", at);
  s.scenario = sc.get<std::string>();
  s.seed = need_u64("seed");
  s.runs_requested = need_u64("runs_requested");
  if (s.runs_requested < 1) throw InvalidInput("runs_requested", "0", "must be >= 1", at);
  s.runs = need_u64("runs");
  const json& va = need("vary");
  if (!va.is_array()) throw InvalidInput("vary", va.dump(), "must be a list of KEY=DIST texts", at);
  for (const auto& v : va) {
    if (!v.is_string() || v.get<std::string>().find('=') == std::string::npos)
      throw InvalidInput("vary", v.dump(), "must be a list of KEY=DIST texts", at);
    s.vary.push_back(v.get<std::string>());
  }
  const json& sh = need("shard");
  const std::string t = sh.is_string() ? sh.get<std::string>() : sh.dump();
  const auto slash = t.find('/');
  if (!sh.is_string() || slash == std::string::npos || !parse_u64(t.substr(0, slash), s.k) ||
      !parse_u64(t.substr(slash + 1), s.m) || s.k < 1 || s.k > s.m || s.m > s.runs_requested)
    throw InvalidInput("shard", t, "must be \"K/M\" with 1 <= K <= M <= runs_requested", at);
  return s;
}

// the runs.csv header nhtrack sweep writes for these vary texts
std::string expected_header(const std::vector<std::string>& vary) {
  std::string h = "run,seed";
  for (const auto& v : vary) {
    std::string key = v.substr(0, v.find('='));
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    h += "," + key;
  }
  h += ",status,outcome,warnings";
  for (const auto& n : sweep_metric_names()) h += "," + n;
  return h + ",message";
}

// one runs.csv record: its text (without the newline), fields, and where each field starts
struct Record {
  std::string text;
  std::vector<std::string> fields;
  std::vector<SourceLocation> at;
};

// Reads runs.csv one record at a time; a quoted field may hold commas, quotes ("") and
// newlines. Only the current record's fields are held, so a big shard costs its text.
class RecordReader {
 public:
  RecordReader(std::string path, const std::string& text) : path_(std::move(path)), text_(text) {}

  // the next record into r; false at the end
  bool next(Record& r) {
    const std::size_t n = text_.size();
    if (i_ >= n) return false;
    r.fields.clear();
    r.at.clear();
    const std::size_t begin = i_;
    std::size_t end = n;
    for (;;) {
      const SourceLocation start{path_, line_, col_};
      std::string cur;
      if (i_ < n && text_[i_] == '"') {
        for (++i_, ++col_;; ++i_) {
          if (i_ >= n)
            throw InvalidInput("runs.csv", "\"" + cur.substr(0, std::min<std::size_t>(40, cur.find('\n'))),
                               "a quoted field is not closed", start);
          const char c = text_[i_];
          if (c == '"' && i_ + 1 < n && text_[i_ + 1] == '"') {
            cur += '"';
            ++i_, col_ += 2;
          } else if (c == '"') {
            ++i_, ++col_;
            break;
          } else {
            cur += c;
            if (c == '\n') ++line_, col_ = 1;
            else ++col_;
          }
        }
        if (i_ < n && text_[i_] != ',' && text_[i_] != '\n')
          throw InvalidInput("runs.csv", std::string(1, text_[i_]),
                             "a quoted field must end at a comma or the line end", {path_, line_, col_});
      } else {
        for (; i_ < n && text_[i_] != ',' && text_[i_] != '\n'; ++i_, ++col_) {
          if (text_[i_] == '"')
            throw InvalidInput("runs.csv", "\"", "a quote may only start a field", {path_, line_, col_});
          cur += text_[i_];
        }
      }
      r.fields.push_back(std::move(cur));
      r.at.push_back(start);
      if (i_ >= n) break;
      if (text_[i_] == ',') {
        ++i_, ++col_;
        continue;
      }
      end = i_;  // the newline
      ++i_, ++line_, col_ = 1;
      break;
    }
    r.text = text_.substr(begin, end - begin);
    if (r.text.empty()) throw InvalidInput("runs.csv", "(empty line)", "blank lines are not allowed", r.at.front());
    return true;
  }

 private:
  std::string path_;
  const std::string& text_;
  std::size_t i_ = 0;
  int line_ = 1, col_ = 1;
};

std::string shard_text(std::uint64_t k, std::uint64_t m) {
  return std::to_string(k) + "/" + std::to_string(m);
}

}  // namespace

void merge_sweeps(const std::vector<std::string>& dirs, std::string& runs_csv,
                  std::string& sweep_json_text) {
  if (dirs.empty()) throw InvalidInput("merge", "", "needs at least one shard directory");
  std::vector<Shard> shards;
  for (const auto& d : dirs) shards.push_back(read_json(d));
  const Shard& first = shards.front();
  const std::string header = expected_header(first.vary);
  const std::vector<std::string> metric_names = sweep_metric_names();
  const std::size_t n_cols = 2 + first.vary.size() + 3 + metric_names.size() + 1;
  const std::size_t status_col = 2 + first.vary.size(), metric0 = status_col + 3;

  // the shards belong to one sweep and cover every shard once
  std::map<std::uint64_t, std::size_t> by_k;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const Shard& s = shards[i];
    const SourceLocation at{s.json_path, 0, 0};
    auto differs = [&](const char* key, const std::string& v) {
      throw InvalidInput(key, v, std::string("differs from ") + first.json_path +
                                     "; shards must come from the same sweep", at);
    };
    if (s.scenario != first.scenario) differs("scenario", s.scenario);
    if (s.seed != first.seed) differs("seed", std::to_string(s.seed));
    if (s.runs_requested != first.runs_requested) differs("runs_requested", std::to_string(s.runs_requested));
    if (s.vary != first.vary) differs("vary", s.j.at("vary").dump());
    if (s.m != first.m)
      throw InvalidInput("shard", shard_text(s.k, s.m),
                         "is of " + std::to_string(s.m) + " shards but " + first.json_path + " is of " +
                             std::to_string(first.m),
                         at);
    const auto [it, fresh] = by_k.emplace(s.k, i);
    if (!fresh)
      throw InvalidInput("shard", shard_text(s.k, s.m), "is given twice (also " + shards[it->second].dir + ")", at);
  }
  if (by_k.size() != first.m) {
    std::string missing;
    int listed = 0;
    std::uint64_t k = 1;
    for (auto it = by_k.begin(); listed < 10 && k <= first.m; ++k) {
      if (it != by_k.end() && it->first == k) {
        ++it;
        continue;
      }
      missing += (listed++ ? ", " : "") + shard_text(k, first.m);
    }
    if (first.m - by_k.size() > static_cast<std::uint64_t>(listed)) missing += ", ...";
    throw InvalidInput("merge", missing,
                       first.m - by_k.size() > 1 ? "shards are missing" : "shard is missing");
  }

  // rows: well formed, each in the shard that claims it, with its seed, none twice or missing
  struct Row {
    std::uint64_t run;
    std::size_t shard;
    int line;          // in shards[shard].csv_path
    std::string text;  // the record as written
  };
  std::vector<Row> all;
  std::vector<std::uint64_t> rows_of(shards.size(), 0);
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const Shard& s = shards[i];
    if (!std::filesystem::is_regular_file(s.csv_path))
      throw InvalidInput("merge", s.dir, "has no runs.csv");
    const std::string text = read_text(s.csv_path);
    RecordReader reader(s.csv_path, text);
    Record rec;
    if (!reader.next(rec)) throw InvalidInput("runs.csv", "(empty)", "has no header", {s.csv_path, 1, 1});
    if (rec.text != header)
      throw InvalidInput("runs.csv", rec.text.substr(0, 60) + (rec.text.size() > 60 ? "..." : ""),
                         "header must be the columns sweep.json's vary gives: " + header,
                         {s.csv_path, 1, 1});
    std::uint64_t count = 0;
    while (reader.next(rec)) {
      ++count;
      if (rec.fields.size() != n_cols)
        throw InvalidInput("runs.csv", std::to_string(rec.fields.size()) + " fields",
                           "a row has " + std::to_string(n_cols) + " (as the header)", rec.at.front());
      std::uint64_t run = 0, seed = 0;
      if (!parse_u64(rec.fields[0], run) || run >= s.runs_requested)
        throw InvalidInput("run", rec.fields[0],
                           "must be a run index in 0.." + std::to_string(s.runs_requested - 1), rec.at[0]);
      if (run % s.m != s.k - 1)
        throw InvalidInput("run", rec.fields[0],
                           "is not in shard " + shard_text(s.k, s.m) + " (its runs i have i mod " +
                               std::to_string(s.m) + " = " + std::to_string(s.k - 1) + ")",
                           rec.at[0]);
      if (!parse_u64(rec.fields[1], seed) || seed != run_seed(s.seed, static_cast<long>(run)))
        throw InvalidInput("seed", rec.fields[1],
                           "is not run " + rec.fields[0] + "'s seed under --seed " + std::to_string(s.seed) +
                               " (" + std::to_string(run_seed(s.seed, static_cast<long>(run))) + ")",
                           rec.at[1]);
      double v = 0;
      for (std::size_t c = 2; c < status_col; ++c)
        if (!parse_csv_number(rec.fields[c], v))
          throw InvalidInput(first.vary[c - 2].substr(0, first.vary[c - 2].find('=')), rec.fields[c],
                             "must be a number", rec.at[c]);
      const std::string& st = rec.fields[status_col];
      const std::string& oc = rec.fields[status_col + 1];
      if (st != "ok" && st != "diverged" && st != "step_limit" && st != "invalid_input")
        throw InvalidInput("status", st, "must be ok, diverged, step_limit or invalid_input", rec.at[status_col]);
      const bool invalid = st == "invalid_input";
      if (invalid ? !oc.empty() : (oc != "converged" && oc != "not_converged" && oc != "diverged" && oc != "collided"))
        throw InvalidInput("outcome", oc.empty() ? "(empty)" : oc,
                           invalid ? "must be empty for invalid_input" : "must be converged, not_converged, collided or diverged",
                           rec.at[status_col + 1]);
      for (std::size_t c = metric0; c + 1 < n_cols; ++c) {
        if (invalid ? !rec.fields[c].empty() : !parse_csv_number(rec.fields[c], v))
          throw InvalidInput(metric_names[c - metric0], rec.fields[c].empty() ? "(empty)" : rec.fields[c],
                             invalid ? "must be empty for invalid_input" : "must be a number", rec.at[c]);
        // a run that ended ok has finite metrics (a non-finite value ends a run as diverged);
        // the percentiles of sweep.json are taken over them
        if (st == "ok" && !std::isfinite(v))
          throw InvalidInput(metric_names[c - metric0], rec.fields[c],
                             "must be finite for a run whose status is ok", rec.at[c]);
      }
      all.push_back({run, i, rec.at[0].line, std::move(rec.text)});
    }
    rows_of[i] = count;
  }
  std::stable_sort(all.begin(), all.end(), [](const Row& a, const Row& b) { return a.run < b.run; });
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (i > 0 && all[i].run == all[i - 1].run)
      throw InvalidInput("run", std::to_string(all[i].run),
                         "appears twice (also " + shards[all[i - 1].shard].csv_path + ":" +
                             std::to_string(all[i - 1].line) + ")",
                         {shards[all[i].shard].csv_path, all[i].line, 1});
    if (all[i].run != i) {
      const std::uint64_t k = i % first.m + 1;
      throw InvalidInput("merge", "run " + std::to_string(i),
                         "is missing (shard " + shard_text(k, first.m) + ", " + shards[by_k.at(k)].csv_path + ")");
    }
  }
  if (all.size() != first.runs_requested) {
    const std::uint64_t k = all.size() % first.m + 1;
    throw InvalidInput("merge", "run " + std::to_string(all.size()),
                       "is missing (shard " + shard_text(k, first.m) + ", " + shards[by_k.at(k)].csv_path + ")");
  }

  for (std::size_t i = 0; i < shards.size(); ++i)
    if (rows_of[i] != shards[i].runs)
      throw InvalidInput("runs", std::to_string(shards[i].runs),
                         "but runs.csv has " + std::to_string(rows_of[i]) + " rows",
                         {shards[i].json_path, 0, 0});

  // the merged runs.csv: the records as written, in run order
  std::string csv = header + "\n";
  std::vector<std::vector<double>> columns(metric_names.size());
  std::vector<SweepFailure> failures;
  std::map<std::string, long> outcomes;
  Record rec;
  for (const Row& r : all) {
    csv += r.text + "\n";
    // the record again, checked above
    RecordReader again(shards[r.shard].csv_path, r.text);
    again.next(rec);
    const auto& f = rec.fields;
    const std::string& st = f[status_col];
    ++outcomes[st == "invalid_input" ? st : f[status_col + 1]];
    if (st != "ok") {
      std::uint64_t seed = 0;
      parse_u64(f[1], seed);
      failures.push_back({static_cast<long>(r.run), seed, st, f.back()});
      continue;
    }
    for (std::size_t k = 0; k < metric_names.size(); ++k) {
      double v = 0;
      parse_csv_number(f[metric0 + k], v);
      columns[k].push_back(v);
    }
  }
  json j = sweep_header_json(first.scenario, first.seed, static_cast<long>(first.runs_requested), first.vary);
  j.update(sweep_stats_json(columns, static_cast<long>(all.size()), failures, outcomes));
  j["shard"] = "1/1";
  double wall = 0, thr = 0;
  long threads = 0;
  for (const auto& s : shards) {
    const auto num = [&](const char* key) {
      return s.j.contains(key) && s.j.at(key).is_number() ? s.j.at(key).get<double>() : 0.0;
    };
    wall = std::max(wall, num("wall_time_s"));
    thr += num("throughput_runs_per_s");
    threads += static_cast<long>(num("threads"));
  }
  j["threads"] = threads;
  j["wall_time_s"] = wall;
  j["throughput_runs_per_s"] = thr;
  runs_csv = std::move(csv);
  sweep_json_text = j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace nhtrack
