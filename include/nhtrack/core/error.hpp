// One exception type for bad input, one status enum for run-time outcomes.
//
// InvalidInput carries the location of the offending value (file, line, column when it came
// from a scenario file; empty otherwise), the dotted field name, the value as text and the
// rule that was broken. what() renders "FILE:LINE:COL: FIELD: VALUE: RULE", dropping the
// location prefix when there is none. what() escapes every byte that would cut or garble the
// line (control bytes such as NUL and newline, DEL, bytes that are not valid UTF-8) as \xNN,
// so a message from a binary file is printed whole; field(), value() and rule() keep the raw
// bytes.
#pragma once

#include <stdexcept>
#include <string>

namespace nhtrack {

struct SourceLocation {
  std::string file;  // empty when the value did not come from a file
  int line = 0;      // 1-based; 0 = unknown
  int column = 0;    // 1-based; 0 = unknown
};

class InvalidInput : public std::runtime_error {
 public:
  InvalidInput(std::string field, std::string value, std::string rule, SourceLocation where = {});

  const std::string& field() const { return field_; }
  const std::string& value() const { return value_; }
  const std::string& rule() const { return rule_; }
  const SourceLocation& where() const { return where_; }

 private:
  std::string field_;
  std::string value_;
  std::string rule_;
  SourceLocation where_;
};

// Formats a double the way messages and YAML output show it (shortest round-trip form).
std::string format_number(double x);

// Run-time outcome of a simulation.
enum class Status {
  kOk,         // reached t_end
  kDiverged,   // a state or output became non-finite
  kStepLimit,  // the adaptive integrator exceeded its step budget or its step underflowed
  kInvalidMeasurement,  // Controller::update: a measurement not finite, or its time not increasing
};

const char* to_string(Status s);

}  // namespace nhtrack
