// Reading a samples CSV: header names, rows, numbers; every error at the CSV's LINE:COL.
#include <charconv>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <set>

#include "../core/csv_line.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/output.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/reference/samples.hpp"

namespace nhtrack {
namespace {

// at most this many rows (docs/scenarios.md, "Limits of the references")
constexpr std::size_t kMaxSampleRows = 1000000;

const std::array<std::string, 6> kRobotNames = {"t_s",       "x_m",       "y_m",
                                                "theta_rad", "v_m_per_s", "w_rad_per_s"};
const std::array<std::string, 6> kReferenceNames = {"t_s",         "x_r_m",       "y_r_m",
                                                    "theta_r_rad", "v_r_m_per_s", "w_r_rad_per_s"};

using Field = detail::CsvField;

std::vector<Field> split(const std::string& line) { return detail::split_csv_line(line); }

std::vector<std::string> names_of(const std::string& header) {
  std::vector<std::string> out;
  for (const Field& f : split(header.substr(0, header.find('\n')))) out.push_back(f.text);
  return out;
}

// every column a samples file or a trace.csv may have
const std::set<std::string>& known_columns() {
  static const std::set<std::string> known = [] {
    std::set<std::string> k(kRobotNames.begin(), kRobotNames.end());
    k.insert(kReferenceNames.begin(), kReferenceNames.end());
    for (int np : {2, 4})
      for (const auto& n : names_of(trace_csv_header(np))) k.insert(n);
    return k;
  }();
  return known;
}

std::string joined(const std::array<std::string, 6>& n, std::size_t a, std::size_t b) {
  std::string s;
  for (std::size_t i = a; i < b; ++i) s += (i > a ? ", " : "") + n[i];
  return s;
}

[[noreturn]] void fail_at(const std::string& path, int line, int col, const std::string& field,
                          const std::string& value, const std::string& rule) {
  throw InvalidInput(field, value, rule, SourceLocation{path, line, col});
}

}  // namespace

const char* to_string(SampleColumns c) {
  return c == SampleColumns::kRobot ? "robot" : "reference";
}

SampleTable read_samples_csv(const std::string& path, SampleColumns columns) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput("file", path, "cannot read file", SourceLocation{path, 0, 0});
  const auto& want = columns == SampleColumns::kRobot ? kRobotNames : kReferenceNames;
  SampleTable tab;
  tab.source = path;
  tab.names = want;
  std::string line;
  if (!std::getline(in, line))
    fail_at(path, 1, 1, "header", "(empty file)",
            "the first line must name the columns, e.g. t_s,x_m,y_m");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  // header: known names, no duplicates, t, x, y present
  const std::vector<Field> head = split(line);
  std::array<int, 6> index = {-1, -1, -1, -1, -1, -1};
  std::set<std::string> seen;
  std::vector<std::string> valid(known_columns().begin(), known_columns().end());
  for (std::size_t c = 0; c < head.size(); ++c) {
    const Field& f = head[c];
    if (!known_columns().count(f.text)) {
      std::string rule = "unknown column";
      const std::string near = nearest(f.text, std::vector<std::string>(want.begin(), want.end()));
      if (!near.empty())
        rule += " (did you mean '" + near + "'?)";
      else
        rule +=
            "; the columns are " + joined(want, 0, 6) + " (trace.csv's other columns are ignored)";
      fail_at(path, 1, f.col, "header", f.text.empty() ? "(empty)" : f.text, rule);
    }
    if (!seen.insert(f.text).second) fail_at(path, 1, f.col, "header", f.text, "duplicate column");
    for (std::size_t k = 0; k < 6; ++k)
      if (f.text == want[k]) index[k] = static_cast<int>(c);
  }
  for (std::size_t k = 0; k < 3; ++k)
    if (index[k] < 0)
      fail_at(path, 1, 1, "header", line,
              "has no column " + want[k] + " (required: " + joined(want, 0, 3) +
                  "; optional: " + joined(want, 3, 6) +
                  (columns == SampleColumns::kRobot ? "" : "; columns: reference") + ")");
  std::vector<double>* dest[6] = {&tab.t_s,       &tab.x_m,       &tab.y_m,
                                  &tab.theta_rad, &tab.v_m_per_s, &tab.w_rad_per_s};
  // the rows' vectors sized once from the file's length (a row has at least 2 bytes a field):
  // no doubling; pages reserved beyond the rows are never touched
  {
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(path, ec);
    const std::size_t guess =
        ec ? 0 : std::min<std::size_t>(bytes / (2 * head.size()) + 1, kMaxSampleRows);
    for (std::size_t k = 0; k < 6; ++k)
      if (index[k] >= 0) dest[k]->reserve(guess);
    tab.line.reserve(guess);
    tab.column.reserve(guess);
  }
  // rows
  int lineno = 1;
  int blank_from = 0;
  while (detail::next_csv_row(in, line, lineno, blank_from)) {
    if (blank_from) fail_at(path, blank_from, 1, "row", "(empty line)", "rows must not be empty");
    // the fit's memory and time grow with the rows (about 1 kB and 2 us a row): bounded
    if (tab.t_s.size() >= kMaxSampleRows)
      fail_at(path, lineno, 1, "rows", "more than " + std::to_string(kMaxSampleRows),
              "a samples file may have at most " + std::to_string(kMaxSampleRows) +
                  " rows (docs/scenarios.md, limits); thin it out or split it into pieces");
    const std::vector<Field> f = split(line);
    if (f.size() != head.size()) {
      const int col =
          f.size() > head.size() ? f[head.size()].col : static_cast<int>(line.size()) + 1;
      fail_at(path, lineno, col, "row", std::to_string(f.size()) + " fields",
              "must have " + std::to_string(head.size()) + " fields, like the header");
    }
    std::array<int, 6> cols = {0, 0, 0, 0, 0, 0};
    for (std::size_t k = 0; k < 6; ++k) {
      if (index[k] < 0) continue;
      const Field& fld = f[static_cast<std::size_t>(index[k])];
      double v = 0.0;
      const char* b = fld.text.data();
      const char* e = b + fld.text.size();
      if (b != e && *b == '+') ++b;  // from_chars takes no leading '+'
      const auto res = std::from_chars(b, e, v);
      if (fld.text.empty() || res.ec != std::errc() || res.ptr != e)
        fail_at(path, lineno, fld.col, want[k], fld.text.empty() ? "(empty)" : fld.text,
                "must be a number");
      if (!std::isfinite(v)) fail_at(path, lineno, fld.col, want[k], fld.text, "must be finite");
      if (k == 0 && !tab.t_s.empty() && !(v > tab.t_s.back()))
        fail_at(path, lineno, fld.col, want[k], fld.text,
                "must be greater than the previous row's " + format_number(tab.t_s.back()) +
                    " (t strictly increasing)");
      dest[k]->push_back(v);
      cols[k] = fld.col;
    }
    tab.line.push_back(lineno);
    tab.column.push_back(cols);
  }
  if (tab.t_s.size() < SampledCurve::kMinRows)
    fail_at(path, tab.line.empty() ? 1 : tab.line.back(), 1, "rows", std::to_string(tab.t_s.size()),
            "a quintic spline needs at least " + std::to_string(SampledCurve::kMinRows) + " rows");
  return tab;
}

}  // namespace nhtrack
