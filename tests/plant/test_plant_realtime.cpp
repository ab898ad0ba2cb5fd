// The plant's real-time promise: after construction, stepping never allocates. This executable
// replaces malloc (ELF interposition: the definitions below are used by ODE's shared library too)
// with counting wrappers around glibc's own allocator, and counts calls during stepping.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <limits>

#include "plant_test_support.hpp"
#include "singularis/plant/plant.hpp"

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* p, size_t size);
void __libc_free(void* p);

static std::atomic<long> g_allocations{0};

void* malloc(size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
}

namespace singularis {
namespace {

TEST(PlantRealtime, SteppingDoesNotAllocate) {
  const Model& m = test::puma();
  const int n = m.dof();
  const long at_start = g_allocations.load();
  Plant plant(m);
  ASSERT_GT(g_allocations.load(), at_start) << "the counting malloc is not in use";  // ODE's world, bodies, joints
  plant.reset(test::vec({0.1, 0.6, -1.4, 0.2, 0.7, -0.3}), VectorX::Zero(n));
  std::mt19937 rng(5u);
  std::vector<VectorX> commands;
  for (int s = 0; s < 3000; ++s) commands.push_back(test::randomVector(n, rng, 150.0));  // saturates, hits stops
  commands[100][2] = std::numeric_limits<double>::quiet_NaN();
  VectorX small = VectorX::Zero(n - 1);

  const long before = g_allocations.load();
  for (int s = 0; s < 3000; ++s) {
    if (s % 7 == 3)
      plant.stepNoCommand();
    else if (s % 11 == 5)
      plant.stepHold();
    else
      plant.step(commands[static_cast<size_t>(s)]);
  }
  plant.step(small);
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0) << "allocations during 3001 steps";
  EXPECT_GT(plant.counters().saturated_steps, 0u);
  EXPECT_EQ(plant.counters().nonfinite_commands, 1u);
  EXPECT_TRUE(plant.output().q.allFinite());
}

}  // namespace
}  // namespace singularis
