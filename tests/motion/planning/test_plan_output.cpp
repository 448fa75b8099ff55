// The plan as BWS_LIFT_PLAN (<= 64 points, exact ends) and as control-rate
// set-points (C2, jerk-bounded, no allocation per tick).
#include "motion/planning/lift_planner.hpp"
#include "motion/planning/plan_message.hpp"
#include "motion/planning/plan_sampler.hpp"
#include "motion/planning/scenarios.hpp"
#include "support/counting_allocator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace bws::planning {
namespace {

LiftPlan phase_change_plan() {
  DeviceConfig c;
  return LiftPlanner(c).plan(test::four_moves()[1].request, 5);
}

TEST(PlanMessage, ResamplesToAtMost64PointsWithExactEnds) {
  const LiftPlan plan = phase_change_plan();
  const bws::lift_plan_t msg = to_lift_plan_message(plan, 7, 123456);
  EXPECT_EQ(msg.plan_id, 7);
  EXPECT_EQ(msg.utime, 123456);
  EXPECT_DOUBLE_EQ(msg.start_s, plan.start_s());
  ASSERT_GE(msg.count, 2);
  ASSERT_LE(msg.count, bws::lift_plan_t::MAX_POINTS);
  EXPECT_EQ(msg.t_s[0], 0.0);
  EXPECT_DOUBLE_EQ(msg.t_s[msg.count - 1], plan.duration_s());
  EXPECT_DOUBLE_EQ(msg.position_m[msg.count - 1], plan.end_state().z_m);
  EXPECT_DOUBLE_EQ(msg.position_m[0], plan.start_state().z_m);
  for (int i = 1; i < msg.count; ++i) {
    EXPECT_GT(msg.t_s[i], msg.t_s[i - 1]);
    const LiftState s = plan.at(msg.start_s + msg.t_s[i]);
    EXPECT_NEAR(msg.position_m[i], s.z_m, 1e-12);
    EXPECT_NEAR(msg.velocity_mps[i], s.v_mps, 1e-12);
  }
  for (int i = msg.count; i < bws::lift_plan_t::MAX_POINTS; ++i) EXPECT_EQ(msg.position_m[i], 0.0);
  // A 10 ms spacing on a plan longer than 0.63 s is capped at 64 points.
  if (plan.duration_s() > 0.64) {
    EXPECT_EQ(msg.count, 64);
  }
  // The message survives LCM encoding.
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  ASSERT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  bws::lift_plan_t back;
  ASSERT_EQ(back.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  EXPECT_EQ(back.count, msg.count);
  EXPECT_EQ(back.position_m[msg.count - 1], msg.position_m[msg.count - 1]);
}

TEST(PlanSampler, StreamsContinuousJerkBoundedSetPointsAtTheControlRate) {
  const LiftPlan plan = phase_change_plan();
  DeviceConfig c;
  PlanSampler sampler(plan);
  const double dt = 1.0 / c.control.rate_hz;
  LiftState prev = sampler.sample(plan.start_s());
  EXPECT_FALSE(sampler.finished());
  double max_jerk = 0.0;
  int ticks = 0;
  for (double t = plan.start_s() + dt; !sampler.finished(); t += dt, ++ticks) {
    const LiftState s = sampler.sample(t);
    const LiftState ref = plan.at(t);
    ASSERT_EQ(s.z_m, ref.z_m);
    ASSERT_EQ(s.v_mps, ref.v_mps);
    const double h = std::min(t, plan.end_s()) - prev.t_s;
    // C2 with |jerk| <= j_max: each quantity changes by its derivative's bound times the step.
    EXPECT_LE(std::abs(s.z_m - prev.z_m), c.lift.speed_max_mps * h + 1e-12);
    EXPECT_LE(std::abs(s.v_mps - prev.v_mps), c.lift.accel_max_mps2 * h + 1e-12);
    if (h > 1e-9) max_jerk = std::max(max_jerk, std::abs(s.a_mps2 - prev.a_mps2) / h);
    prev = s;
  }
  EXPECT_LE(max_jerk, c.lift.jerk_max_mps3 + 1e-6);
  EXPECT_GT(ticks, 10);
  EXPECT_EQ(prev.z_m, plan.end_state().z_m);
  // Before the start: the start state; after a jump back the cursor recovers.
  EXPECT_EQ(sampler.sample(plan.start_s() - 1.0).z_m, plan.start_state().z_m);
  const double mid = plan.start_s() + plan.duration_s() / 2;
  EXPECT_EQ(sampler.sample(mid).z_m, plan.at(mid).z_m);
}

TEST(PlanSampler, AllocatesNothingPerTick) {
  const LiftPlan plan = phase_change_plan();
  PlanSampler sampler(plan);
  double sum = 0.0;
  const long before = bws::test::g_allocations.load();
  for (int k = 0; k < 5000; ++k) sum += sampler.sample(plan.start_s() + k * 1e-3).z_m;
  EXPECT_EQ(bws::test::g_allocations.load() - before, 0);
  EXPECT_GT(sum, 0.0);
  std::vector<int> v(3);  // the counter sees allocations
  EXPECT_GT(bws::test::g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace bws::planning
