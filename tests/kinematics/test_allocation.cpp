// Zero heap allocations per sample in the online path (angles + segmentation),
// checked with a counting global operator new for this test binary.
#include "kinematics/angles.hpp"
#include "kinematics/segmentation.hpp"
#include "synthetic.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
}

// The replacements below allocate with malloc and release with free, a
// matched pair. GCC (seen with -O2 -fsanitize=address,undefined) inlines a
// sized delete into a caller whose pointer came from `operator new` and
// reports free() on it as mismatched; that warning does not apply to a
// replaced global operator new, so it is silenced for these definitions only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
// The nothrow forms must be replaced too: libstdc++'s std::stable_sort takes
// its buffer from operator new(n, nothrow) and returns it through the sized
// delete above, so an unreplaced nothrow new (ASan's) paired with our free()
// is an alloc-dealloc mismatch under AddressSanitizer.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace bws::kinematics {
namespace {

TEST(Allocation, OnlinePathAllocatesNothingPerSample) {
  test::SyntheticGait g;
  g.walk_s = 20;
  g.noise_deg = 0.5;
  const auto frames = g.frames();
  const JointAngleEstimator est(test::SyntheticGait::identity());
  auto seg = std::make_unique<GaitSegmenter>(100.0);
  AngleSample s;
  int events = 0, cycles = 0;
  const long before = g_allocations.load();
  for (const auto& f : frames) {
    est.compute(f, s);
    seg->push(s);
    events += seg->n_events();
    cycles += seg->n_cycles();
  }
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0) << "over " << frames.size() << " samples";
  EXPECT_GT(events, 50);  // the path really segmented
  EXPECT_GT(cycles, 20);
  // The counter works: a vector allocation is seen.
  auto v = std::make_unique<std::vector<int>>(10);
  EXPECT_GT(g_allocations.load(), after);
}

}  // namespace
}  // namespace bws::kinematics
