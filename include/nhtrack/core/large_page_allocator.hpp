// An allocator for one large buffer written once from start to end (the simulation trace).
//
// A block of at least kLargeBlockBytes (1 MiB) is mapped on its own, aligned to 2 MiB and
// rounded up to a multiple of 2 MiB, and marked MADV_HUGEPAGE, so that Linux backs it with
// transparent huge pages where it can (THP mode "madvise" or "always"). A fresh process then
// takes one page fault per 2 MiB when it first writes the buffer, instead of one per 4 KiB.
// That matters where a first touch is expensive: on the virtual machine of docs/performance.md
// a 4 KiB first-touch fault costs tens of microseconds, and the 1.3 MB trace of a 40 s run took
// more time in page faults than the simulation itself. A freed block of up to 16 MiB stays
// mapped for the next block of its rounded size (at most two such, src/core/large_blocks.cpp),
// so that a run after a run in one process neither faults nor zeroes its pages again. Smaller blocks use std::allocator; large
// ones on other systems, or in a library built with AddressSanitizer (so that it still checks
// the trace's bounds), use operator new. The choice is made inside the library
// (src/core/large_blocks.cpp), so every translation unit frees a block the way it was taken.
#pragma once

#include <cstddef>
#include <memory>

namespace nhtrack {

inline constexpr std::size_t kLargeBlockBytes = std::size_t{1} << 20;  // 1 MiB

namespace detail {
void* allocate_large_block(std::size_t bytes, std::size_t alignment);  // throws std::bad_alloc
void free_large_block(void* p, std::size_t bytes, std::size_t alignment) noexcept;
}  // namespace detail

template <class T>
struct LargePageAllocator {
  using value_type = T;

  LargePageAllocator() = default;
  template <class U>
  LargePageAllocator(const LargePageAllocator<U>&) noexcept {}  // NOLINT: rebinding

  T* allocate(std::size_t n) {
    if (n * sizeof(T) >= kLargeBlockBytes)
      return static_cast<T*>(detail::allocate_large_block(n * sizeof(T), alignof(T)));
    return std::allocator<T>{}.allocate(n);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) >= kLargeBlockBytes) {
      detail::free_large_block(p, n * sizeof(T), alignof(T));
      return;
    }
    std::allocator<T>{}.deallocate(p, n);
  }

  template <class U>
  bool operator==(const LargePageAllocator<U>&) const noexcept {
    return true;
  }
};

}  // namespace nhtrack
