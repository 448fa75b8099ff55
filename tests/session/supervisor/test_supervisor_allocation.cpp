// Supervisor::tick() allocates nothing, in a healthy session and through every
// kind of fault, escalation, refused and accepted resume: checked with a
// counting global operator new for this test binary.
#include "rig.hpp"
#include "support/counting_allocator.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

using bws::test::g_allocations;

namespace bws::supervisor {
namespace {

TEST(Allocation, TickAllocatesNothingThroughFaultsAndResumes) {
  auto r = std::make_unique<test::Rig>();
  Transition drained;
  int transitions = 0;
  const long before = g_allocations.load();
  for (int round = 0; round < 20; ++round) {
    r->run_until(r->in.t_us + 20'000);
    r->imu_alive[round % kNumSegments] = false;  // degrade
    r->run_until(r->in.t_us + 60'000);
    r->force_frozen = true;  // stuck load cell -> hold
    r->run_until(r->in.t_us + 520'000);
    r->in.operator_resume = true;  // refused: both causes still active
    r->step();
    r->imu_alive[round % kNumSegments] = true;
    r->force_frozen = false;
    r->in.console_motion_active = true;  // console lost (never connected) -> raised in hold
    r->step();
    r->in.console_motion_active = false;
    r->step();
    r->in.operator_resume = true;  // accepted
    r->step();
    while (r->sup.pop_transition(drained)) ++transitions;
  }
  r->in.bus_off = true;  // stop, and a refused resume from stop
  r->step();
  r->in.operator_resume = true;
  r->step();
  while (r->sup.pop_transition(drained)) ++transitions;
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0);
  EXPECT_EQ(r->sup.state(), SafeState::Stop);
  EXPECT_EQ(transitions, 20 * 5 + 2);  // imu, stuck, refused, console, resumed per round
  // The counter works: a vector allocation is seen.
  auto v = std::make_unique<std::vector<int>>(10);
  EXPECT_GT(g_allocations.load(), after);
}

}  // namespace
}  // namespace bws::supervisor
