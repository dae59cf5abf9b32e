// libFuzzer target: the samples CSV reader and the spline fit. The input is written to a
// file (the reader takes a path). Bad input must end as InvalidInput.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "nhtrack/core/error.hpp"
#include "nhtrack/reference/samples.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/nhtrack_fuzz_samples_" + std::to_string(getpid()) + ".csv";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  nhtrack::SamplesSpec spec;
  spec.file = path;
  try {
    const auto c = nhtrack::SampledCurve::load(spec);
    (void)c->sample(0, 0.0);
  } catch (const nhtrack::InvalidInput&) {
  }
  return 0;
}
