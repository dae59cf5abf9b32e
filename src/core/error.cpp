#include "nhtrack/core/error.hpp"

#include <charconv>
#include <cmath>

namespace nhtrack {
namespace {

std::string render(const std::string& field, const std::string& value, const std::string& rule,
                   const SourceLocation& where) {
  std::string out;
  if (!where.file.empty()) {
    out.append(where.file);
    if (where.line > 0) {
      out.append(":").append(std::to_string(where.line));
      if (where.column > 0) out.append(":").append(std::to_string(where.column));
    }
    out.append(": ");
  }
  out.append(field).append(": ").append(value).append(": ").append(rule);
  return out;
}

}  // namespace

InvalidInput::InvalidInput(std::string field, std::string value, std::string rule,
                           SourceLocation where)
    : std::runtime_error(render(field, value, rule, where)),
      field_(std::move(field)),
      value_(std::move(value)),
      rule_(std::move(rule)),
      where_(std::move(where)) {}

std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

const char* to_string(Status s) {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kDiverged:
      return "diverged";
    case Status::kStepLimit:
      return "step_limit";
  }
  return "unknown";
}

}  // namespace nhtrack
