// The controller board's loop on the host (mcu/device.hpp): frames on standard input, answers
// on standard output. Built like the firmware (-fno-exceptions -fno-rtti, NHTRACK_FLOAT for the
// float controller), it is the host's float controller that the emulated board is compared
// with, and the float controller of the single-precision tests (tests/mcu_test.sh).
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <new>

#include "device.hpp"

namespace {

std::uint32_t allocated_bytes = 0;

int read_byte(void*) {
  static unsigned char buf[4096];
  static ssize_t have = 0, at = 0;
  if (at == have) {
    have = ::read(0, buf, sizeof buf);
    at = 0;
    if (have <= 0) return -1;
  }
  return buf[at++];
}

void write_all(void*, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(1, p, n);
    if (w <= 0) std::_Exit(1);
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

std::uint32_t allocated(void*) { return allocated_bytes; }

}  // namespace

// every allocation counted (the 'C' frame reports those after set-up: 0 when update allocates nothing)
void* operator new(std::size_t n) {
  allocated_bytes += static_cast<std::uint32_t>(n);
  if (void* p = std::malloc(n ? n : 1)) return p;
  std::abort();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

int main() {
  nhtrack::device::Port port;
  port.read_byte = read_byte;
  port.write = write_all;
  port.allocated = allocated;
  return nhtrack::device::run(port);
}
