// Internal: one line of a comma-separated file split into its fields, each trimmed of blanks
// and with the 1-based column of its first non-blank character (for FILE:LINE:COL messages).
// Used by the reference samples' reader (src/reference/samples_csv.cpp) and the identification
// log's (src/sim/identify_io.cpp).
#pragma once

#include <istream>
#include <string>
#include <vector>

namespace nhtrack::detail {

struct CsvField {
  std::string text;
  int col = 1;  // 1-based column of its first non-blank character
};

inline std::vector<CsvField> split_csv_line(const std::string& line) {
  std::vector<CsvField> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string::npos ? line.size() : comma;
    std::size_t a = start, b = end;
    while (a < b && (line[a] == ' ' || line[a] == '\t')) ++a;
    while (b > a && (line[b - 1] == ' ' || line[b - 1] == '\t')) --b;
    out.push_back({line.substr(a, b - a), static_cast<int>((a < end ? a : start) + 1)});
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// The next non-blank line of a file's body (a trailing CR removed, lineno advanced past it);
// false at the end. blank_line is the number of the first blank line met so far (0: none), so
// that the caller can refuse a blank line followed by a row; blank lines at the end are fine.
inline bool next_csv_row(std::istream& in, std::string& line, int& lineno, int& blank_line) {
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") != std::string::npos) return true;
    if (!blank_line) blank_line = lineno;
  }
  return false;
}

}  // namespace nhtrack::detail
