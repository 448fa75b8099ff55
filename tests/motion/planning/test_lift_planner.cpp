// Plans of the four move kinds: every limit and zone holds at every millisecond,
// the goal is reached exactly, the same seed gives the same bytes (in any
// order), another seed another valid plan, and bad requests are refused with
// messages that name the value and the limit.
#include "motion/planning/lift_planner.hpp"
#include "motion/planning/plan_checks.hpp"
#include "motion/planning/scenarios.hpp"

#include "core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace bws::planning {
namespace {

using ::testing::HasSubstr;
using test::dense_violation;
using test::four_moves;

std::string refusal(const LiftPlanner& planner, const MoveRequest& r, uint64_t seed = 1) {
  try {
    planner.plan(r, seed);
  } catch (const Error& e) {
    return e.what();
  }
  return "(planned)";
}

bool same_bytes(const LiftPlan& a, const LiftPlan& b) {
  return a.segments.size() == b.segments.size() &&
         std::memcmp(a.segments.data(), b.segments.data(), a.segments.size() * sizeof(JerkSegment)) == 0;
}

class FourMoves : public ::testing::TestWithParam<PlannerKind> {};

TEST_P(FourMoves, SatisfyEveryLimitAndZoneAtEveryMillisecond) {
  DeviceConfig c;
  PlannerOptions o;
  o.planner = GetParam();
  if (o.planner == PlannerKind::KPIECE1) {
    // KPIECE1 has no goal sampling: it needs a wider goal region (docs/planning.md).
    o.goal_tolerance_z_m = 0.02;
    o.goal_tolerance_v_mps = 0.10;
    o.goal_tolerance_a_mps2 = 1.0;
  }
  const LiftPlanner planner(c, o);
  for (const auto& sc : four_moves()) {
    for (uint64_t seed : {1u, 2u, 3u}) {
      SCOPED_TRACE(sc.name + " seed " + std::to_string(seed));
      const LiftPlan plan = planner.plan(sc.request, seed);
      EXPECT_EQ(dense_violation(plan, c, sc.request), "");
      EXPECT_EQ(plan.kind, sc.request.kind);
      EXPECT_GT(plan.planned_segments, 0u);  // OMPL planned part of the move, not only the final approach
      EXPECT_LE(plan.iterations, o.max_iterations * plan.attempts);
      EXPECT_GE(plan.attempts, 1u);
      EXPECT_LE(plan.attempts, o.attempts);
      EXPECT_LE(plan.end_s(), sc.request.start.t_s + sc.request.max_duration_s + 1e-9);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Planners, FourMoves,
                         ::testing::Values(PlannerKind::RRT, PlannerKind::KPIECE1, PlannerKind::SST),
                         [](const ::testing::TestParamInfo<PlannerKind>& p) { return std::string(planner_kind_name(p.param)); });

TEST(LiftPlanner, LongMoveWithoutPatientUsesTheSpeedButNotMore) {
  DeviceConfig c;
  const LiftPlanner planner(c);
  MoveRequest r;
  r.kind = MoveKind::ToRest;
  r.start = {0.0, 0.70, 0.0, 0.0};
  r.goal = {0.0, c.lift.park_position_m, 0.0, 0.0};
  r.max_duration_s = 6.0;
  const LiftPlan plan = planner.plan(r, 11);
  EXPECT_EQ(dense_violation(plan, c, r), "");
  // 0.7 m at <= 0.5 m/s takes at least 1.4 s.
  EXPECT_GE(plan.duration_s(), 1.4);
}

TEST(LiftPlanner, HarnessSlackZoneIsHeldWhileThePelvisRises) {
  // The pelvis rises 6 cm in 0.4 s (a patient standing up); a lift that stayed
  // put would let the harness go slack, so the plan must climb with it.
  DeviceConfig c;
  const LiftPlanner planner(c);
  MoveRequest r;
  r.kind = MoveKind::ParkedToTracking;
  r.pelvis = PelvisPath({{0.0, 0.88}, {0.2, 0.88}, {0.6, 0.94}, {3.0, 0.94}});
  const double slack = c.harness.rest_length_m + c.harness.slack_margin_m;
  r.start = {0.0, 0.88 + slack + 0.01, 0.0, 0.0};
  r.goal = {0.0, 0.94 + slack + 0.02, 0.0, 0.0};
  r.max_stretch_m = 0.075;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const LiftPlan plan = planner.plan(r, seed);
    EXPECT_EQ(dense_violation(plan, c, r), "") << "seed " << seed;
    EXPECT_GE(plan.at(0.6).z_m, 0.94 + slack - 1e-9);
  }
}

TEST(LiftPlanner, OverLiftZoneIsHeldWhileThePelvisDrops) {
  // The pelvis drops 5 cm in 0.4 s (the patient sags into the harness); a lift
  // that stayed put would over-stretch the harness, so the plan must come down.
  DeviceConfig c;
  const LiftPlanner planner(c);
  MoveRequest r;
  r.kind = MoveKind::RecoveryAfterHold;
  r.pelvis = PelvisPath({{0.0, 0.92}, {0.2, 0.92}, {0.6, 0.87}, {3.0, 0.87}});
  const double rest = c.harness.rest_length_m;
  r.start = {0.0, 0.92 + rest + 0.06, 0.0, 0.0};
  r.goal = {0.0, 0.87 + rest + 0.04, 0.0, 0.0};
  r.max_stretch_m = 0.075;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const LiftPlan plan = planner.plan(r, seed);
    EXPECT_EQ(dense_violation(plan, c, r), "") << "seed " << seed;
    EXPECT_LE(plan.at(0.6).z_m, 0.87 + rest + 0.075 + 1e-9);
  }
}

TEST(LiftPlanner, SameSeedGivesIdenticalBytesInAnyOrder) {
  DeviceConfig c;
  const auto moves = four_moves();
  const LiftPlanner planner(c);
  const LiftPlan a1 = planner.plan(moves[0].request, 42);
  const LiftPlan b1 = planner.plan(moves[1].request, 43);
  const LiftPlan b2 = planner.plan(moves[1].request, 43);  // order changed
  const LiftPlan a2 = LiftPlanner(c).plan(moves[0].request, 42);  // another planner object
  EXPECT_TRUE(same_bytes(a1, a2));
  EXPECT_TRUE(same_bytes(b1, b2));
  EXPECT_EQ(a1.iterations, a2.iterations);
  EXPECT_FALSE(same_bytes(a1, b1));
  // The other planners too.
  for (PlannerKind kind : {PlannerKind::RRT, PlannerKind::KPIECE1}) {
    PlannerOptions o;
    o.planner = kind;
    const LiftPlanner p(c, o);
    const LiftPlan x1 = p.plan(moves[2].request, 9);
    const LiftPlan y = p.plan(moves[3].request, 10);
    const LiftPlan x2 = LiftPlanner(c, o).plan(moves[2].request, 9);
    EXPECT_TRUE(same_bytes(x1, x2)) << planner_kind_name(kind);
    EXPECT_FALSE(same_bytes(x1, y)) << planner_kind_name(kind);
  }
}

TEST(LiftPlanner, RestartsAreDeterministicToo) {
  // A per-attempt budget far below the median need (to_rest: ~130 iterations)
  // makes the first attempts fail; a later attempt, with its own seed-derived
  // streams, succeeds, and does so identically every time. The budget is
  // sized for the gentler 3 m/s^2 / 60 m/s^3 limits, under which a move needs
  // more iterations than 20.
  DeviceConfig c;
  c.lift.accel_max_mps2 = 3.0;
  c.lift.jerk_max_mps3 = 60.0;
  PlannerOptions o;
  o.max_iterations = 20;
  o.attempts = 100;
  const LiftPlanner planner(c, o);
  const MoveRequest& r = four_moves()[2].request;
  const LiftPlan p1 = planner.plan(r, 77);
  const LiftPlan p2 = planner.plan(r, 77);
  EXPECT_GT(p1.attempts, 1u);
  EXPECT_EQ(p1.attempts, p2.attempts);
  EXPECT_LE(p1.iterations, p1.attempts * o.max_iterations);
  EXPECT_TRUE(same_bytes(p1, p2));
  EXPECT_EQ(dense_violation(p1, c, r), "");
}

TEST(LiftPlanner, DifferentSeedGivesADifferentValidPlan) {
  DeviceConfig c;
  const auto moves = four_moves();
  const LiftPlanner planner(c);
  for (const auto& sc : moves) {
    const LiftPlan p1 = planner.plan(sc.request, 100);
    const LiftPlan p2 = planner.plan(sc.request, 101);
    EXPECT_FALSE(same_bytes(p1, p2)) << sc.name;
    EXPECT_EQ(dense_violation(p2, c, sc.request), "") << sc.name;
  }
}

TEST(LiftPlanner, RefusesStartsAndGoalsOutsideTheZones) {
  DeviceConfig c;  // the values the expected messages quote, pinned
  c.lift.position_min_m = 0.60;
  c.lift.position_max_m = 1.60;
  c.lift.end_stop_margin_m = 0.02;
  c.lift.speed_max_mps = 0.5;
  const LiftPlanner planner(c);
  MoveRequest r = four_moves()[1].request;  // phase change while walking
  MoveRequest low = r;
  low.start.z_m = 0.61;
  EXPECT_THAT(refusal(planner, low),
              HasSubstr("planning (phase_change): start position 0.61 m is below the lowest allowed 0.62 m "
                        "(lift.position_min_m 0.6 + lift.end_stop_margin_m 0.02)"));
  MoveRequest slack = r;
  slack.start.z_m = r.pelvis.height_at(r.start.t_s) + c.harness.rest_length_m;
  EXPECT_THAT(refusal(planner, slack), HasSubstr("is below the harness slack limit"));
  MoveRequest fast = r;
  fast.start.v_mps = 0.6;
  EXPECT_THAT(refusal(planner, fast), HasSubstr("start velocity 0.6 m/s exceeds lift.speed_max_mps 0.5"));
  MoveRequest high_goal = r;
  high_goal.goal.z_m = 1.59;
  EXPECT_THAT(refusal(planner, high_goal), HasSubstr("goal position 1.59 m is above the highest allowed 1.58 m"));
  MoveRequest over = r;
  over.goal.z_m = r.pelvis.max_height(6.0, 8.5) + c.harness.rest_length_m + *r.max_stretch_m + 0.005;  // over-lift everywhere
  EXPECT_THAT(refusal(planner, over), HasSubstr("stays outside the harness zones over the whole horizon"));
  MoveRequest goal_fast = r;
  goal_fast.goal.v_mps = -0.5;
  EXPECT_THAT(refusal(planner, goal_fast), HasSubstr("goal velocity -0.5 m/s exceeds lift.speed_max_mps 0.5"));
  MoveRequest at_limit = r;  // inside the zone, but closer to the slack limit than the check margin
  at_limit.start.z_m = r.pelvis.height_at(r.start.t_s) + c.harness.rest_length_m + c.harness.slack_margin_m + 1e-6;
  EXPECT_THAT(refusal(planner, at_limit), HasSubstr("is within the planner's check margin"));
  MoveRequest late_pelvis = r;
  late_pelvis.start.t_s = 5.0;
  EXPECT_THAT(refusal(planner, late_pelvis), HasSubstr("the pelvis path starts at"));
}

TEST(LiftPlanner, RefusesNonFiniteInputs) {
  DeviceConfig c;
  const LiftPlanner planner(c);
  MoveRequest r = four_moves()[2].request;
  MoveRequest a = r;
  a.start.z_m = std::nan("");
  EXPECT_THAT(refusal(planner, a), HasSubstr("planning (to_rest): start state is not finite"));
  MoveRequest b = r;
  b.goal.v_mps = INFINITY;
  EXPECT_THAT(refusal(planner, b), HasSubstr("goal state is not finite"));
  MoveRequest d = r;
  d.max_duration_s = std::nan("");
  EXPECT_THAT(refusal(planner, d), HasSubstr("max_duration_s (nan) must be finite and > 0"));
  MoveRequest s = r;
  s.max_stretch_m = std::nan("");
  EXPECT_THAT(refusal(planner, s), HasSubstr("max_stretch_m (nan) is not finite"));
}

TEST(LiftPlanner, SaysSoWhenTheIterationBudgetRunsOut) {
  DeviceConfig c;
  PlannerOptions o;
  o.max_iterations = 5;
  const LiftPlanner planner(c, o);
  MoveRequest r;
  r.start = {0.0, 0.70, 0.0, 0.0};
  r.goal = {0.0, 1.50, 0.0, 0.0};
  EXPECT_THAT(refusal(planner, r),
              HasSubstr("no solution within the iteration budget of 4 x 5 iterations (planner SST, seed 1"));
  // A goal that is only reachable too late for the horizon: never solvable.
  MoveRequest too_far = r;
  too_far.max_duration_s = 1.0;  // 0.8 m at 0.5 m/s needs >= 1.6 s
  EXPECT_THAT(refusal(LiftPlanner(c), too_far), HasSubstr("no solution within the iteration budget of 4 x 5000 iterations"));
}

TEST(LiftPlanner, RefusesBadOptionsAndConfig) {
  DeviceConfig c;
  PlannerOptions o;
  o.min_control_steps = 5;
  o.max_control_steps = 2;
  EXPECT_THROW(LiftPlanner(c, o), Error);
  try {
    LiftPlanner p(c, o);
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("min_control_steps (5) <= max_control_steps (2)"));
  }
  DeviceConfig bad;
  bad.lift.speed_max_mps = -1.0;
  EXPECT_THROW(LiftPlanner{bad}, Error);
}

}  // namespace
}  // namespace bws::planning
