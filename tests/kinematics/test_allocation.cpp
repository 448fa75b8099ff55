// Zero heap allocations per sample in the online path (angles + segmentation),
// checked with a counting global operator new for this test binary.
#include "kinematics/angles.hpp"
#include "kinematics/segmentation.hpp"
#include "synthetic.hpp"
#include "support/counting_allocator.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

using bws::test::g_allocations;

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
