// The control tick allocates nothing (DESIGN.md §3): the lift loop — device
// reads, supervisor, trajectory, controller, envelope, device writes and the
// messages it pushes on the ring — over thousands of ticks in every mode,
// against the simulated plant. Checked with a counting global operator new.
#include "core/error.hpp"
#include "motion/planning/lift_planner.hpp"
#include "session/lift/lift_loop.hpp"
#include "support/counting_allocator.hpp"
#include "support/loop_rig.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bws::session {
namespace {

com_prediction_t prediction(int cycle, double height_m) {
  com_prediction_t p{};
  p.cycle_index = cycle;
  p.body_height_m = height_m;
  p.duration_s = 1.1;
  for (int i = 0; i < 100; ++i) p.height_norm[i] = 0.55 + 0.01 * std::sin(2 * M_PI * 2 * i / 100.0);
  for (int i = 0; i < 99; ++i) p.dt_s[i] = p.duration_s / 100.0;
  return p;
}

TEST(LoopAllocation, TheControlTickAllocatesNothingInAnyMode) {
  test::LoopRig r;
  LiftDemand d;
  d.support_ratio = 0.3;
  r.start(d);
  LiftLoop& loop = r.loop;
  control::MessageRing& ring = r.ring;

  // Everything that may allocate happens before counting: the plan, the predictions.
  planning::LiftPlanner planner(r.setup.device);
  planning::MoveRequest req;
  req.kind = planning::MoveKind::ParkedToTracking;
  req.start = {0.0, r.rig.lift().read().position_m, 0.0, 0.0};
  req.goal = {0.0, req.start.z_m + 0.02, 0.0, 0.0};
  req.pelvis = planning::PelvisPath::constant(0.0, 6.0, r.setup.standing_pelvis_m);
  loop.follow_plan(planner.plan(req, 7));

  const long before = test::g_allocations.load();
  auto run = [&](int ticks) { r.run(ticks); };
  run(3000);  // planned move, then constant BWS
  const long after_force = test::g_allocations.load();
  loop.on_prediction(prediction(0, 1.70), 3.0, r.t_us);  // the trajectory is rebuilt in preallocated slots
  const long after_push = test::g_allocations.load();
  d.mode = motion::LiftMode::Vcha;
  loop.request(d);
  run(3000);
  d.mode = motion::LiftMode::Blend;
  d.beta = 0.5;
  d.treadmill_mps = 1.0;
  loop.request(d);
  run(3000);
  loop.operator_pause();  // hold through the supervisor
  run(1000);
  const long after = test::g_allocations.load();
  EXPECT_EQ(after_force - before, 0) << "planned move + constant BWS ticks";
  EXPECT_EQ(after - after_push, 0) << "VCHA, blend and hold ticks";
  EXPECT_EQ(after_push - after_force, 0) << "taking a prediction into the trajectory";
  EXPECT_EQ(loop.safety_state(), supervisor::SafeState::Hold);
  EXPECT_GT(ring.pushed(), 1000);
  auto probe = std::make_unique<int>(1);  // the counter works
  EXPECT_GT(test::g_allocations.load(), after);
}

}  // namespace
}  // namespace bws::session
