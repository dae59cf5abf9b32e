// One controller update and one ODE right-hand side allocate nothing: every operator new is
// counted while they run.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#include "nhtrack/sim/closed_loop.hpp"
#include "test_util.hpp"

namespace {
std::atomic<long> g_news{0};
}

// every replaceable form is overridden so that allocation and release always pair up
// (sanitizers check that)
namespace {
void* counted(std::size_t n, std::size_t align = 0) noexcept {
  ++g_news;
  if (n == 0) n = 1;
  if (align <= alignof(std::max_align_t)) return std::malloc(n);
  return std::aligned_alloc(align, (n + align - 1) / align * align);
}
}  // namespace

void* operator new(std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  if (void* p = counted(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  if (void* p = counted(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  std::free(p);
}

using namespace nhtrack;

TEST(NoAlloc, CounterSeesAllocations) {
  const long before = g_news;
  auto* v = new std::vector<double>(100);
  delete v;
  EXPECT_GE(g_news - before, 2);
}

TEST(NoAlloc, ControllerUpdateAndRhsAllocateNothing) {
  for (const char* name : {"parallel", "garage"}) {
    for (bool kanayama : {false, true}) {
      for (bool friction : {false, true}) {
        Scenario sc = test::builtin(name);
        if (kanayama) sc.velocity_controller.kind = VelocityControllerKind::kKanayama;
        sc.torque_controller.model_friction = friction;
        const ClosedLoop loop(sc);
        const State s = loop.initial_state();
        const ReferenceSample r = loop.reference().sample(1.0);
        VelocityCommand cmd;
        TorqueOutput out;
        State ds{};
        const long before = g_news;
        // one controller update: velocity law with its rate, torque law and estimator rates
        compute(loop.velocity_controller(), 1.0, {s[0], s[1], s[2]}, {s[3], s[4]}, r, cmd);
        loop.torque_controller().compute({s[3], s[4]}, cmd, Vec4(s[5], s[6], s[7], s[8]),
                                         Vec3(s[9], s[10], s[11]), out);
        // one right-hand side
        loop.rhs(s, ds, 1.0);
        EXPECT_EQ(g_news - before, 0) << name << " kanayama=" << kanayama;
        EXPECT_TRUE(std::isfinite(ds[3]));
      }
    }
  }
}
