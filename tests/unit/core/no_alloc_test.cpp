// Proves the control tick never touches the heap: this binary replaces operator new/delete and
// the C allocator with counting versions, and 10,000 ticks of each number type must count zero.
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "boogie/core/controller.hpp"

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void __libc_free(void*);

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

extern "C" void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
extern "C" void free(void* p) { __libc_free(p); }

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = __libc_malloc(n != 0 ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }

namespace boogie::core {
namespace {

template <class T>
long allocations_during_ticks(int ticks) {
  Controller<T> controller(ControllerConfig{}, Gait::kTripod);
  JointSensors<T> sensors{};
  CpgInput<T> input{};
  const long before = g_allocations.load();
  for (int n = 0; n < ticks; ++n) {
    if (n == ticks / 2) controller.set_gait(Gait::kWave);
    const auto& out = controller.tick(sensors, input);
    sensors.q_rad = out.q_ref_rad;
  }
  return g_allocations.load() - before;
}

TEST(NoAllocation, TheCounterSeesAllocations) {
  const long before = g_allocations.load();
  void* volatile p = std::malloc(8);
  std::free(p);
  auto* volatile q = new int(3);
  delete q;
  EXPECT_EQ(g_allocations.load() - before, 2);
}

TEST(NoAllocation, TenThousandFloatTicksAllocateNothing) { EXPECT_EQ(allocations_during_ticks<float>(10000), 0); }

TEST(NoAllocation, TenThousandFixedTicksAllocateNothing) { EXPECT_EQ(allocations_during_ticks<Q7_24>(10000), 0); }

}  // namespace
}  // namespace boogie::core
