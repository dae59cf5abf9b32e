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

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS)
#define NHTRACK_HAS_EXCEPTIONS 1
#define NHTRACK_THROW(...) throw __VA_ARGS__
#else
#define NHTRACK_HAS_EXCEPTIONS 0
#define NHTRACK_THROW(...)                                    \
  do {                                                        \
    ::nhtrack::detail::record_failure(__VA_ARGS__);           \
    return;                                                   \
  } while (0)
#endif

#if NHTRACK_HAS_EXCEPTIONS
class InvalidInput : public std::runtime_error {
#else
// without exceptions nothing throws it: the same message, without std::runtime_error (whose
// run-time support a board need not link)
class InvalidInput {
#endif
 public:
  InvalidInput(std::string field, std::string value, std::string rule, SourceLocation where = {});

  const std::string& field() const { return field_; }
  const std::string& value() const { return value_; }
  const std::string& rule() const { return rule_; }
  const SourceLocation& where() const { return where_; }
#if !NHTRACK_HAS_EXCEPTIONS
  const char* what() const noexcept { return what_.c_str(); }
#endif

 private:
#if !NHTRACK_HAS_EXCEPTIONS
  std::string what_;
#endif
  std::string field_;
  std::string value_;
  std::string rule_;
  SourceLocation where_;
};

// Builds without exceptions (-fno-exceptions: the controller for a microcontroller, the
// library nhtrack::controller). A check that would throw InvalidInput records it instead in
// the innermost ErrorCapture alive on this thread (the first failure only) and returns from
// the function it is in; a failure with no capture alive calls std::abort, as an uncaught
// exception would end the program. With exceptions, NHTRACK_THROW throws and an ErrorCapture
// never sees a failure.
//
//   nhtrack::ErrorCapture check;                 // no-exception builds
//   nhtrack::Controller ctl(params, state);
//   if (check.failed()) report(check.message()); // "FIELD: VALUE: rule", the same message


class ErrorCapture {
 public:
  ErrorCapture();  // a caller's capture: it keeps the failure (message())
  // the library's own (around a check it must stop after): it hands a failure on to the
  // enclosing capture, and with none calls std::abort (the rule above)
  struct Internal {};
  explicit ErrorCapture(Internal);
  ~ErrorCapture();  // hands a failure on to the enclosing capture, if there is one
  ErrorCapture(const ErrorCapture&) = delete;
  ErrorCapture& operator=(const ErrorCapture&) = delete;
  bool failed() const { return failed_; }
  const std::string& message() const { return message_; }  // what() of the first failure
  const std::string& field() const { return field_; }

 private:
  friend void detail_record(ErrorCapture*, const InvalidInput&);
  ErrorCapture* outer_;
  bool internal_ = false;
  bool failed_ = false;
  std::string message_, field_;
};

namespace detail {
// the innermost capture records e (if it has no failure yet); std::abort without one
void record_failure(const InvalidInput& e);
}  // namespace detail

// Formats a double the way messages and YAML output show it (shortest round-trip form).
std::string format_number(double x);
#if defined(NHTRACK_FLOAT)
// the float build's values as floats (shortest round trip: 0.1f is "0.1", as the host writes it)
std::string format_number(float x);
#endif

// Run-time outcome of a simulation.
enum class Status {
  kOk,         // reached t_end
  kDiverged,   // a state or output became non-finite
  kStepLimit,  // the adaptive integrator exceeded its step budget or its step underflowed
  kInvalidMeasurement,  // Controller::update: a measurement not finite, or its time not increasing
};

const char* to_string(Status s);

}  // namespace nhtrack
