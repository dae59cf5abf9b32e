// splitmix64 (Steele, Lea, Flood 2014): one step of the generator, a bijective 64-bit mixer.
// Seeds the sensing noise streams and draws a sweep's values; both must stay bit-identical.
#pragma once

#include <cstdint>

namespace nhtrack::detail {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace nhtrack::detail
