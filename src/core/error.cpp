#include "nhtrack/core/error.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace nhtrack {
namespace {

// Appends s with every byte that would cut or garble a terminal line escaped as \xNN: control
// bytes (NUL, newline, escape, ...), DEL, and bytes that are not part of valid UTF-8. Valid
// UTF-8 (θ, ², ...) is kept as it is.
void append_escaped(std::string& out, const std::string& s) {
  static const char* hex = "0123456789abcdef";
  auto esc = [&](unsigned char c) {
    out.append("\\x").push_back(hex[c >> 4]);
    out.push_back(hex[c & 15]);
  };
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n;) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) {
      esc(c);
      ++i;
      continue;
    }
    if (c < 0x80) {
      out.push_back(static_cast<char>(c));
      ++i;
      continue;
    }
    // a UTF-8 lead byte and its continuation bytes (no overlong forms, no surrogates)
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xbf;
    if (c >= 0xc2 && c <= 0xdf) len = 2;
    else if (c >= 0xe0 && c <= 0xef) {
      len = 3;
      if (c == 0xe0) lo = 0xa0;
      if (c == 0xed) hi = 0x9f;
    } else if (c >= 0xf0 && c <= 0xf4) {
      len = 4;
      if (c == 0xf0) lo = 0x90;
      if (c == 0xf4) hi = 0x8f;
    }
    bool valid = len > 0 && i + len <= n;
    for (std::size_t k = 1; valid && k < len; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      const unsigned l = k == 1 ? lo : 0x80, h = k == 1 ? hi : 0xbf;
      valid = d >= l && d <= h;
    }
    if (!valid) {
      esc(c);
      ++i;
      continue;
    }
    out.append(s, i, len);
    i += len;
  }
}

std::string render(const std::string& field, const std::string& value, const std::string& rule,
                   const SourceLocation& where) {
  std::string out;
  if (!where.file.empty()) {
    append_escaped(out, where.file);
    if (where.line > 0) {
      out.append(":").append(std::to_string(where.line));
      if (where.column > 0) out.append(":").append(std::to_string(where.column));
    }
    out.append(": ");
  }
  append_escaped(out, field);
  out.append(": ");
  append_escaped(out, value);
  out.append(": ");
  append_escaped(out, rule);
  return out;
}

}  // namespace

InvalidInput::InvalidInput(std::string field, std::string value, std::string rule,
                           SourceLocation where)
#if NHTRACK_HAS_EXCEPTIONS
    : std::runtime_error(render(field, value, rule, where)),
#else
    : what_(render(field, value, rule, where)),
#endif
      field_(std::move(field)),
      value_(std::move(value)),
      rule_(std::move(rule)),
      where_(std::move(where)) {}

namespace {
// the innermost capture of this thread (of the program, on a board without threads:
// NHTRACK_NO_THREADS, mcu/build.sh)
#if defined(NHTRACK_NO_THREADS)
ErrorCapture* g_capture = nullptr;
#else
thread_local ErrorCapture* g_capture = nullptr;
#endif
}  // namespace

void detail_record(ErrorCapture* c, const InvalidInput& e) {
  if (c->failed_) return;
  c->failed_ = true;
  c->message_ = e.what();
  c->field_ = e.field();
}

ErrorCapture::ErrorCapture() : outer_(g_capture) { g_capture = this; }

ErrorCapture::ErrorCapture(Internal) : outer_(g_capture), internal_(true) { g_capture = this; }

ErrorCapture::~ErrorCapture() {
  g_capture = outer_;
  if (failed_ && internal_ && !outer_) std::abort();  // nobody to tell: as an uncaught exception
  if (failed_ && outer_ && !outer_->failed_) {
    outer_->failed_ = true;
    outer_->message_ = message_;
    outer_->field_ = field_;
  }
}

void detail::record_failure(const InvalidInput& e) {
  if (!g_capture) std::abort();  // as an exception nobody catches
  detail_record(g_capture, e);
}

namespace {

// the shortest text that reads back to x (to_chars), and nan, inf, -inf
template <class T>
std::string shortest(T x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

}  // namespace

std::string format_number(double x) { return shortest(x); }

#if defined(NHTRACK_FLOAT)
std::string format_number(float x) { return shortest(x); }
#endif

const char* to_string(Status s) {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kDiverged:
      return "diverged";
    case Status::kStepLimit:
      return "step_limit";
    case Status::kInvalidMeasurement:
      return "invalid_measurement";
  }
  return "unknown";
}

}  // namespace nhtrack
