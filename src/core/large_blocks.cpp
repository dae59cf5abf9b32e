#include <array>
#include <cstdint>
#include <mutex>
#include <new>
#include <utility>

#include "nhtrack/core/large_page_allocator.hpp"

#if defined(__linux__) && !defined(__SANITIZE_ADDRESS__)
#include <sys/mman.h>
#define NHTRACK_LARGE_PAGES 1
#endif

namespace nhtrack::detail {
namespace {
[[maybe_unused]] constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;  // 2 MiB
[[maybe_unused]] std::size_t rounded(std::size_t bytes) {
  return (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
}

#if defined(NHTRACK_LARGE_PAGES)
// Freed mappings kept for the next block of the same rounded length (a run after a run: the
// benchmark's loop, a script calling simulate() again), so that it does not map, fault and
// zero its huge pages again: at most kKept mappings of at most kKeptMaxBytes each (32 MiB in
// all), until the process ends.
constexpr std::size_t kKept = 2;
constexpr std::size_t kKeptMaxBytes = std::size_t{16} << 20;
struct Kept {
  void* p = nullptr;
  std::size_t len = 0;
};
std::mutex kept_mu;
std::array<Kept, kKept> kept;

void* take_kept(std::size_t len) {
  if (len > kKeptMaxBytes) return nullptr;
  const std::lock_guard<std::mutex> lock(kept_mu);
  for (Kept& k : kept)
    if (k.p && k.len == len) return std::exchange(k.p, nullptr);
  return nullptr;
}

bool keep(void* p, std::size_t len) {
  if (len > kKeptMaxBytes) return false;
  const std::lock_guard<std::mutex> lock(kept_mu);
  for (Kept& k : kept)
    if (!k.p) {
      k = {p, len};
      return true;
    }
  return false;
}
#endif
}  // namespace

void* allocate_large_block(std::size_t bytes, std::size_t alignment) {
#if defined(NHTRACK_LARGE_PAGES)
  if (alignment <= kHugePageBytes) {
    const std::size_t len = rounded(bytes);
    if (void* p = take_kept(len)) return p;
    // map one huge page more than needed, then trim to a 2 MiB-aligned range
    void* raw = ::mmap(nullptr, len + kHugePageBytes, PROT_READ | PROT_WRITE,
                       MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) throw std::bad_alloc();
    const auto base = reinterpret_cast<std::uintptr_t>(raw);
    const std::uintptr_t start = (base + kHugePageBytes - 1) & ~(std::uintptr_t{kHugePageBytes} - 1);
    if (start > base) ::munmap(raw, start - base);
    const std::uintptr_t end = start + len, map_end = base + len + kHugePageBytes;
    if (map_end > end) ::munmap(reinterpret_cast<void*>(end), map_end - end);
    ::madvise(reinterpret_cast<void*>(start), len, MADV_HUGEPAGE);  // advice only: may fail
    return reinterpret_cast<void*>(start);
  }
#endif
  return ::operator new(bytes, std::align_val_t(alignment));
}

void free_large_block(void* p, std::size_t bytes, std::size_t alignment) noexcept {
#if defined(NHTRACK_LARGE_PAGES)
  if (alignment <= kHugePageBytes) {
    if (!keep(p, rounded(bytes))) ::munmap(p, rounded(bytes));
    return;
  }
#endif
  ::operator delete(p, bytes, std::align_val_t(alignment));
}

}  // namespace nhtrack::detail
