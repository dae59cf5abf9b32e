// The firmware's board support on QEMU's mps2-an386 / mps2-an500: the vector table and reset
// handler, UART0 (CMSDK APB UART at 0x40004000) for the frames, SysTick as the update timer,
// semihosting to stop the emulator, and the C++ run-time pieces a -fno-exceptions program
// needs (a fixed set-up arena in place of a heap, and the library's throw helpers as stops).
#include <cstddef>
#include <cstdint>
#include <new>

#include "../device.hpp"

extern "C" {
extern std::uint32_t __data_load, __data_start, __data_end, __bss_start, __bss_end, __stack_bottom,
    __stack_top;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
void reset_handler();
void fault_handler();
}

namespace {

volatile std::uint32_t* reg(std::uintptr_t a) { return reinterpret_cast<volatile std::uint32_t*>(a); }

// CMSDK APB UART0: DATA, STATE (bit 0 TX full, bit 1 RX full), CTRL (bit 0 TX, bit 1 RX enable),
// BAUDDIV (>= 16)
constexpr std::uintptr_t kUart = 0x40004000;
// SysTick: CSR, RVR, CVR (a 24-bit down counter on the processor clock)
constexpr std::uintptr_t kSysTick = 0xE000E010;

// ARM semihosting (BKPT 0xAB): SYS_EXIT_EXTENDED with ADP_Stopped_ApplicationExit and the
// status as its subcode, which QEMU returns as its own exit status: 0 after the 'E' frame;
// 1 the link broke; 3 the set-up arena is full; 4 a library precondition (a throw helper);
// 5 abort or a failed assertion; 6 a fault; 7 a call to malloc
[[noreturn]] void semihost_exit(int status) {
  static std::uint32_t block[2];
  block[0] = 0x20026u;
  block[1] = static_cast<std::uint32_t>(status);
  register std::uint32_t r0 asm("r0") = 0x20;
  register std::uint32_t* r1 asm("r1") = block;
  asm volatile("bkpt 0xab" : : "r"(r0), "r"(r1) : "memory");
  for (;;) {
  }
}

// waits for a byte asleep (WFI, woken by the receive interrupt, which stays masked: PRIMASK is
// set, so no handler runs), so that the emulator's main loop delivers the next byte at once
// instead of competing with a polling loop
int uart_read(void*) {
  while ((*reg(kUart + 4) & 2u) == 0) asm volatile("wfi" ::: "memory");
  const int b = static_cast<int>(*reg(kUart) & 0xFFu);
  *reg(kUart + 0xC) = 2u;        // INTCLEAR: receive
  *reg(0xE000E280) = 1u;         // NVIC ICPR: UART0 receive (IRQ 0) no longer pending
  return b;
}

void uart_write(void*, const std::uint8_t* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    while (*reg(kUart + 4) & 1u) {
    }
    *reg(kUart) = p[i];
  }
}

// SysTick counts down: the elapsed ticks are start - now (mod 2^24)
std::uint32_t systick_up(void*) { return (0u - *reg(kSysTick + 8)) & 0xFFFFFFu; }

// the set-up arena: the parameter checks' message strings (std::string) are built here; nothing
// is freed, and update allocates nothing (the 'C' frames report the count)
alignas(8) unsigned char arena[16384];
std::size_t arena_used = 0;
std::uint32_t arena_allocated(void*) { return static_cast<std::uint32_t>(arena_used); }

// The stack's high-water mark: reset_handler fills the stack below its own frame with a
// pattern; the deepest word no longer holding it is as far as the stack has grown since
// (a lower bound only if a frame wrote the pattern itself, which is one chance in 2^32)
constexpr std::uint32_t kStackPaint = 0x5AC3A55Au;
std::uint32_t stack_used(void*) {
  const std::uint32_t* p = &__stack_bottom;
  while (p < &__stack_top && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(p));
}

// a calibration loop of 2 n + 1 instructions (mov, then subs and bne n times; the last
// bne not taken), timed by SysTick: the host converts update ticks into instructions with it
std::uint32_t calibration_ticks(std::uint32_t n) {
  const std::uint32_t t0 = systick_up(nullptr);
  asm volatile(
      "mov r0, %0\n"
      "1: subs r0, r0, #1\n"
      "bne 1b\n"
      :
      : "r"(n)
      : "r0", "cc");
  return (systick_up(nullptr) - t0) & 0xFFFFFFu;
}

}  // namespace

void* operator new(std::size_t n) {
  n = (n + 7u) & ~std::size_t{7};
  if (arena_used + n > sizeof arena) semihost_exit(3);
  void* p = arena + arena_used;
  arena_used += n;
  return p;
}
void operator delete(void*) noexcept {}
void operator delete(void*, std::size_t) noexcept {}


// libstdc++'s throw helpers (a -fno-exceptions program calls them on a broken precondition,
// e.g. a string too long) stop the board instead of unwinding
namespace std {
void __throw_bad_alloc() { semihost_exit(4); }
void __throw_length_error(const char*) { semihost_exit(4); }
void __throw_logic_error(const char*) { semihost_exit(4); }
void __throw_out_of_range_fmt(const char*, ...) { semihost_exit(4); }
}  // namespace std

extern "C" {
void abort() { semihost_exit(5); }
void __assert_func(const char*, int, const char*, const char*) { semihost_exit(5); }
// No heap. Eigen's small-matrix solvers (the 4 x 4 inverse of Gamma, the matrix exponential of
// the hold map) reference malloc for workspaces beyond EIGEN_STACK_ALLOCATION_LIMIT (128 KiB),
// which 8 x 8 matrices never need: if one were ever called, the board stops (status 7) and the
// processor-in-the-loop test fails. newlib's allocator (_malloc_r, _sbrk) is not linked.
void* malloc(std::size_t) { semihost_exit(7); }
void free(void* p) {
  if (p) semihost_exit(7);
}
void* calloc(std::size_t, std::size_t) { semihost_exit(7); }
void* realloc(void*, std::size_t) { semihost_exit(7); }
}

int main() {
  // UART0 on, SysTick free-running on the processor clock
  *reg(kUart + 0x10) = 16;
  *reg(kUart + 8) = 3u | 8u;  // TX, RX enabled; RX interrupt enabled (only to wake WFI)
  asm volatile("cpsid i" ::: "memory");
  *reg(0xE000E100) = 1u;  // NVIC ISER: UART0 receive (IRQ 0)
  *reg(kSysTick + 4) = 0xFFFFFFu;
  *reg(kSysTick + 8) = 0;
  *reg(kSysTick) = 5;  // enable, processor clock, no interrupt
  nhtrack::device::Port port;
  port.read_byte = uart_read;
  port.write = uart_write;
  port.ticks = systick_up;
  port.ticks_mask = 0xFFFFFFu;
  port.allocated = arena_allocated;
  port.stack_used = stack_used;
  constexpr std::uint32_t kLoops = 100000;
  port.calibration_ticks = calibration_ticks(kLoops);
  port.calibration_instructions = 2 * kLoops + 1;
  semihost_exit(nhtrack::device::run(port));
}

extern "C" void reset_handler() {
  // .data from its load address, .bss zeroed, the FPU on (CPACR: CP10 and CP11 full access)
  for (std::uint32_t *s = &__data_load, *d = &__data_start; d < &__data_end;) *d++ = *s++;
  for (std::uint32_t* d = &__bss_start; d < &__bss_end;) *d++ = 0;
  // the stack below this frame (less a margin for the loop itself) gets the pattern
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* d = &__stack_bottom; d < sp - 16;) *d++ = kStackPaint;
#if defined(__ARM_FP)
  *reg(0xE000ED88) |= 0xFu << 20;
  asm volatile("dsb\n isb" ::: "memory");
#endif
  for (auto f = __init_array_start; f < __init_array_end; ++f) (*f)();
  main();
}

extern "C" void fault_handler() { semihost_exit(6); }

// the vector table: the initial stack pointer, reset, then the faults (NMI to usage fault)
__attribute__((section(".vectors"), used)) void (*const vectors[16])() = {
    reinterpret_cast<void (*)()>(&__stack_top), reset_handler, fault_handler, fault_handler,
    fault_handler, fault_handler, fault_handler, nullptr, nullptr, nullptr, nullptr,
    fault_handler, fault_handler, nullptr, fault_handler, fault_handler};
