// The planner's building blocks: pelvis path, zones and their messages, the
// exact constant-jerk integration and the exact final approach.
#include "motion/planning/final_approach.hpp"
#include "motion/planning/lift_zones.hpp"
#include "motion/planning/pelvis_path.hpp"

#include "core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace bws::planning {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PelvisPath, InterpolatesLinearlyAndHoldsBeyondTheEnds) {
  const PelvisPath p({{0.0, 0.90}, {1.0, 0.92}, {2.0, 0.88}});
  EXPECT_DOUBLE_EQ(p.height_at(-1.0), 0.90);
  EXPECT_DOUBLE_EQ(p.height_at(0.5), 0.91);
  EXPECT_DOUBLE_EQ(p.height_at(1.5), 0.90);
  EXPECT_DOUBLE_EQ(p.height_at(3.0), 0.88);
  EXPECT_DOUBLE_EQ(p.min_height(0.25, 1.75), 0.89);
  EXPECT_DOUBLE_EQ(p.max_height(0.25, 1.75), 0.92);
  EXPECT_NEAR(p.max_slope_change_mps(), 0.06, 1e-12);  // +0.02 m/s -> -0.04 m/s
  EXPECT_DOUBLE_EQ(p.min_spacing_s(), 1.0);
}

TEST(PelvisPath, RefusesBadSamplesNamingTheIndex) {
  EXPECT_THAT(error_of([] { PelvisPath({{0.0, 0.9}, {0.0, 0.9}}); }),
              HasSubstr("sample 1 time 0.000000 s does not increase"));
  EXPECT_THAT(error_of([] { PelvisPath({{0.0, 0.9}, {1.0, std::nan("")}}); }), HasSubstr("sample 1 is not finite"));
}

// The zone tests pin the config values their expected numbers use.
DeviceConfig pinned_config() {
  DeviceConfig c;
  c.lift.position_min_m = 0.60;
  c.lift.position_max_m = 1.60;
  c.lift.end_stop_margin_m = 0.02;
  c.lift.speed_max_mps = 0.5;
  c.lift.accel_max_mps2 = 3.0;
  c.harness.rest_length_m = 0.45;
  c.harness.slack_margin_m = 0.02;
  return c;
}

TEST(LiftZones, BoundsFollowThePelvisAndTheEndStops) {
  const DeviceConfig c = pinned_config();
  const LiftZones z(c, PelvisPath({{0.0, 0.90}, {1.0, 1.20}}), 0.10);
  EXPECT_DOUBLE_EQ(z.z_min(), 0.62);
  EXPECT_DOUBLE_EQ(z.z_max(), 1.58);
  EXPECT_DOUBLE_EQ(z.lower_at(0.0), 0.90 + 0.45 + 0.02);
  EXPECT_DOUBLE_EQ(z.upper_at(0.0), 0.90 + 0.45 + 0.10);
  EXPECT_DOUBLE_EQ(z.upper_at(1.0), 1.58);  // the end stop is lower than the over-lift limit there
  EXPECT_TRUE(z.contains({0.0, 1.40, 0.1, 1.0}));
  EXPECT_FALSE(z.contains({0.0, 1.36, 0.0, 0.0}));  // slack
  EXPECT_FALSE(z.contains({0.0, 1.40, 0.0, 0.0}, 0.04));  // the margin shrinks the band
  EXPECT_FALSE(z.contains({0.0, 1.40, 0.51, 0.0}));
  EXPECT_FALSE(z.contains({0.0, 1.40, 0.0, 3.1}));
  EXPECT_FALSE(z.contains({0.0, std::nan(""), 0.0, 0.0}));
  const LiftZones free_lift(c, PelvisPath(), std::nullopt);
  EXPECT_TRUE(free_lift.contains({0.0, 0.70, 0.0, 0.0}));
}

TEST(LiftZones, ViolationsNameTheValueAndTheLimit) {
  const DeviceConfig c = pinned_config();
  const LiftZones z(c, PelvisPath::constant(0.0, 5.0, 0.90), 0.10);
  EXPECT_EQ(z.violation("start", {0.0, 0.61, 0.0, 0.0}),
            "start position 0.61 m is below the lowest allowed 0.62 m (lift.position_min_m 0.6 + "
            "lift.end_stop_margin_m 0.02)");
  EXPECT_THAT(z.violation("goal", {0.0, 1.59, 0.0, 0.0}),
              HasSubstr("goal position 1.59 m is above the highest allowed 1.58 m (lift.position_max_m 1.6"));
  EXPECT_THAT(z.violation("start", {1.0, 1.30, 0.0, 0.0}),
              HasSubstr("start position 1.3 m at t 1 s is below the harness slack limit 1.37 m (pelvis 0.9 m"));
  EXPECT_THAT(z.violation("start", {1.0, 1.50, 0.0, 0.0}), HasSubstr("above the over-lift limit 1.45 m"));
  EXPECT_THAT(z.violation("start", {1.0, 1.40, 0.7, 0.0}), HasSubstr("velocity 0.7 m/s exceeds lift.speed_max_mps 0.5"));
  EXPECT_THAT(z.violation("start", {1.0, 1.40, 0.0, -4.0}),
              HasSubstr("acceleration -4 m/s^2 exceeds lift.accel_max_mps2 3"));
  EXPECT_EQ(z.violation("start", {1.0, 1.40, 0.0, 0.0}), "");
}

TEST(LiftZones, AGoalIsReachableIfItIsInsideTheHarnessBandAtSomeTime) {
  const DeviceConfig c = pinned_config();
  const LiftZones z(c, PelvisPath({{0.0, 0.90}, {1.0, 0.80}}), 0.10);
  // 1.30 m is slack at t = 0 (limit 1.37) but inside once the pelvis is at 0.80 (limit 1.27).
  EXPECT_EQ(z.unreachable("goal", 1.30, 0.0, 1.0), "");
  EXPECT_THAT(z.unreachable("goal", 1.30, 0.0, 0.3),
              HasSubstr("it stays outside the harness zones over the whole horizon [0, 0.3] s"));
  EXPECT_THAT(z.unreachable("goal", 1.60, 0.0, 1.0), HasSubstr("above the highest allowed 1.58 m"));
}

TEST(JerkIntegration, ConstantJerkMatchesTheClosedFormAndComposes) {
  const LiftState s{2.0, 1.0, 0.2, -1.0};
  const LiftState e = integrate_jerk(s, 30.0, 0.1);
  EXPECT_NEAR(e.z_m, 1.0 + 0.2 * 0.1 - 0.5 * 0.01 + 30.0 * 0.001 / 6.0, 1e-15);
  EXPECT_NEAR(e.v_mps, 0.2 - 0.1 + 15.0 * 0.01, 1e-15);
  EXPECT_NEAR(e.a_mps2, 2.0, 1e-14);
  EXPECT_DOUBLE_EQ(e.t_s, 2.1);
  const LiftState twice = integrate_jerk(integrate_jerk(s, 30.0, 0.05), 30.0, 0.05);
  EXPECT_NEAR(twice.z_m, e.z_m, 1e-14);
  EXPECT_NEAR(twice.v_mps, e.v_mps, 1e-14);
  EXPECT_NEAR(twice.a_mps2, e.a_mps2, 1e-13);
}

TEST(FinalApproach, ReachesTheGoalExactlyWithinTheJerkLimit) {
  const FinalApproachSettings set{60.0, 0.01, 20};
  const LiftState from{1.0, 1.40, 0.05, 0.4}, goal{0.0, 1.41, -0.02, 0.0};
  const auto segs = final_approach(from, goal, set, [](const LiftState&) { return true; });
  ASSERT_TRUE(segs.has_value());
  const LiftState end = (*segs)[2].end();
  EXPECT_NEAR(end.z_m, goal.z_m, 1e-12);
  EXPECT_NEAR(end.v_mps, goal.v_mps, 1e-12);
  EXPECT_NEAR(end.a_mps2, goal.a_mps2, 1e-11);
  for (const auto& s : *segs) EXPECT_LE(std::abs(s.jerk_mps3), 60.0);
  EXPECT_NEAR((*segs)[1].t0_s, (*segs)[0].t0_s + (*segs)[0].duration_s, 1e-15);
  // The shortest duration whose jerks fit is taken: one step shorter does not fit.
  const int k = static_cast<int>(std::lround((*segs)[0].duration_s / set.step_s));
  FinalApproachSettings shorter = set;
  shorter.max_steps = k - 1;
  EXPECT_FALSE(final_approach(from, goal, shorter, [](const LiftState&) { return true; }).has_value());
}

TEST(FinalApproach, RespectsTheValidityTest) {
  const FinalApproachSettings set{60.0, 0.01, 20};
  const LiftState from{0.0, 1.40, 0.0, 0.0}, goal{0.0, 1.42, 0.0, 0.0};
  const auto free_path = final_approach(from, goal, set, [](const LiftState&) { return true; });
  ASSERT_TRUE(free_path.has_value());
  // Forbid the speeds the shortest approach needs: a longer, slower one is found instead.
  double vmax_fast = 0.0;
  for (const auto& s : *free_path)
    for (int i = 0; i <= 10; ++i) vmax_fast = std::max(vmax_fast, std::abs(s.at(s.t0_s + s.duration_s * i / 10).v_mps));
  const double cap = 0.8 * vmax_fast;
  const auto slow = final_approach(from, goal, set, [cap](const LiftState& s) { return std::abs(s.v_mps) <= cap; });
  ASSERT_TRUE(slow.has_value());
  EXPECT_GT((*slow)[0].duration_s, (*free_path)[0].duration_s);
  EXPECT_FALSE(final_approach(from, goal, set, [](const LiftState& s) { return s.z_m < 1.41; }).has_value());
}

}  // namespace
}  // namespace bws::planning
