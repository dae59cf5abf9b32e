// libFuzzer target: the expression reference compiler (muparser check, GiNaC, program, table).
// Input: x, a newline, y (y = "t" if there is no newline). Bad input must end as InvalidInput;
// any other exception, a crash or a sanitizer report is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "nhtrack/core/error.hpp"
#include "nhtrack/reference/expression.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string in(reinterpret_cast<const char*>(data), size);
  const auto nl = in.find('\n');
  nhtrack::ExpressionSpec spec;
  spec.x = in.substr(0, nl);
  spec.y = nl == std::string::npos ? "t" : in.substr(nl + 1);
  spec.parameters = {{"a", 1.5}, {"k", 0.25}};
  try {
    const auto c = nhtrack::ExpressionCurve::compile(spec, 5.0, "reference");
    (void)c->sample(2.5);
  } catch (const nhtrack::InvalidInput&) {
  }
  return 0;
}
