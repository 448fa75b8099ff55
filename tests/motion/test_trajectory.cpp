// Lift trajectory: set-points and time steps against hand-computed values,
// C0/C1/C2 continuity across cycle boundaries, blends and offset changes,
// extrapolation when a prediction is late, refusal leaves it unchanged.
#include "motion/lift_trajectory.hpp"

#include "core/error.hpp"
#include "prediction_fixture.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>

namespace bws::motion {
namespace {

using ::testing::HasSubstr;

TrajectoryConfig config() {
  TrajectoryConfig c = trajectory_config(DeviceConfig{}, 10000.0);  // rest 0.45 m, pretension 40 N
  c.height_offset_m = 0.02;
  return c;
}

// Jumps across t: sampled at t - eps and t + eps. A C2 function moves by
// about 2 eps |ż|, 2 eps |z̈|, 2 eps |jerk| there; a discontinuity is mm,
// cm/s or m/s^2. Bounds at eps = 1e-7 s: 1e-6 m, 1e-5 m/s, 1e-3 m/s^2.
struct Jump {
  double z, v, a;
};
Jump jump_at(LiftTrajectory& tr, double t) {
  const double eps = 1e-7;
  const auto before = tr.sample(t - eps);
  const auto after = tr.sample(t + eps);
  return {std::fabs(after.z - before.z), std::fabs(after.v - before.v), std::fabs(after.a - before.a)};
}
void expect_continuous(const Jump& j, const char* where) {
  EXPECT_LT(j.z, 1e-6) << where;
  EXPECT_LT(j.v, 1e-5) << where;
  EXPECT_LT(j.a, 1e-3) << where;
}

TEST(Trajectory, PointsAndTimeStepsMatchHandComputation) {
  TrajectoryConfig c = config();
  c.smoothing_harmonics = 0;  // the points as predicted (smoothing: the next test)
  LiftTrajectory tr(c);
  auto p = test::make_prediction(0, 1.2, 1.80);
  p.dt_s[10] = 0.015;  // one longer step, one shorter: non-uniform times are honoured
  p.dt_s[11] = 0.009;
  tr.push(p, 10.0);
  // z_i = h_i * 1.80 + 0.45 + 40 / 10000 + 0.02
  for (int i : {0, 1, 11, 12, 50, 99}) {
    EXPECT_NEAR(tr.newest_knot_position(i), p.height_norm[i] * 1.80 + 0.45 + 0.004 + 0.02, 1e-12) << i;
    EXPECT_NEAR(tr.sample(tr.newest_knot_time(i)).z, tr.newest_knot_position(i), 1e-12) << i;
  }
  EXPECT_NEAR(tr.newest_knot_time(0), 10.0, 1e-12);
  EXPECT_NEAR(tr.newest_knot_time(11), 10.0 + 10 * 0.012 + 0.015, 1e-12);
  EXPECT_NEAR(tr.newest_knot_time(12), 10.0 + 10 * 0.012 + 0.015 + 0.009, 1e-12);
  EXPECT_NEAR(tr.newest_knot_time(99), 10.0 + 97 * 0.012 + 0.024, 1e-12);
  // Point 0 of the repeated cycle, one closing step after point 99.
  EXPECT_NEAR(tr.newest_cycle_end_s(), 11.2, 1e-12);
  EXPECT_NEAR(tr.sample(11.2).z, tr.newest_knot_position(0), 1e-12);
}

TEST(Trajectory, APredictedCycleIsSmoothedToItsFirstHarmonics) {
  // The double bump plus point-to-point noise of +-0.2 mm (the kind an LSTM's
  // output carries; alternating, it is the 50th harmonic, orthogonal to the
  // fit's 17 terms): smoothed to 8 harmonics the knots lie on the clean curve
  // (measured 1e-12 mm; allowed 0.02 mm), and the peak jerk, which the noise
  // drove to thousands of m/s^3, is the curve's own. Random noise:
  // test_harmonic_smoothing.cpp.
  auto peak_jerk = [](LiftTrajectory& tr, double t0, double T) {
    double peak = 0.0, last_a = tr.sample(t0).a;
    for (double t = t0 + 1e-3; t < t0 + T; t += 1e-3) {
      const double a = tr.sample(t).a;
      peak = std::max(peak, std::fabs(a - last_a) / 1e-3);
      last_a = a;
    }
    return peak;
  };
  const double H = 1.75, T = 1.1;
  com_prediction_t clean = test::make_prediction(0, T, H);
  com_prediction_t noisy = clean;
  for (int i = 0; i < 100; ++i) noisy.height_norm[i] += (i % 2 == 0 ? 0.0002 : -0.0002) / H;
  TrajectoryConfig raw_config = config();
  raw_config.smoothing_harmonics = 0;
  LiftTrajectory smoothed(config()), raw(raw_config), reference(raw_config);
  smoothed.push(noisy, 0.0);
  raw.push(noisy, 0.0);
  reference.push(clean, 0.0);
  double worst = 0.0;
  for (int i = 0; i < 100; ++i)
    worst = std::max(worst, std::fabs(smoothed.newest_knot_position(i) - reference.newest_knot_position(i)));
  EXPECT_LT(worst, 2e-5);
  EXPECT_NEAR(std::fabs(raw.newest_knot_position(7) - reference.newest_knot_position(7)), 2e-4, 1e-12);
  const double jerk_clean = peak_jerk(reference, 0.0, T), jerk_smoothed = peak_jerk(smoothed, 0.0, T),
               jerk_raw = peak_jerk(raw, 0.0, T);
  EXPECT_GT(jerk_raw, 1000.0);
  EXPECT_LT(jerk_smoothed, 1.2 * jerk_clean + 1.0);
  std::cout << "[ figure ] +-0.2 mm point noise: knots within " << worst * 1e3 << " mm of the clean cycle; peak jerk "
            << jerk_raw << " m/s^3 raw, " << jerk_smoothed << " smoothed, " << jerk_clean << " clean\n";
}

TEST(Trajectory, SplineFollowsASmoothCycleToMicrometres) {
  // Two bumps per cycle: z = c + A cos(4 pi t / T). A periodic cubic spline
  // through 100 samples reproduces it to O(h^4): about 0.1 um here, and its
  // derivatives to 0.1 mm/s and 0.05 m/s^2.
  LiftTrajectory tr(config());
  const double T = 1.0, H = 1.75, A = 0.012 * H, w = 4.0 * 3.14159265358979323846 / T;
  tr.push(test::make_prediction(0, T, H), 0.0);
  double ez = 0, ev = 0, ea = 0;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * 1e-3 + 0.3e-3;
    const auto s = tr.sample(t);
    ez = std::max(ez, std::fabs(s.z - (0.55 * H + 0.474 + A * std::cos(w * t))));
    ev = std::max(ev, std::fabs(s.v + A * w * std::sin(w * t)));
    ea = std::max(ea, std::fabs(s.a + A * w * w * std::cos(w * t)));
  }
  EXPECT_LT(ez, 1e-6);
  EXPECT_LT(ev, 1e-4);
  EXPECT_LT(ea, 5e-2);
}

TEST(Trajectory, ContinuousAcrossCycleBoundariesAndBlends) {
  TrajectoryConfig c = config();
  LiftTrajectory tr(c);
  double start = 0.0;
  int cycle = 0;
  auto p = test::make_prediction(cycle, 1.1);
  tr.push(p, start);
  for (int k = 0; k < 8; ++k) {
    // Each cycle differs: duration, mean height and phase change.
    const double end = start + p.duration_s;
    tr.sample(end - 0.01);
    p = test::make_prediction(++cycle, 1.0 + 0.05 * (k % 3), 1.75, 0.54 + 0.004 * (k % 2), 0.01 + 0.002 * k, 0.3 * k);
    tr.push(p, end);
    expect_continuous(jump_at(tr, end), "cycle start / blend start");
    const double blend_end = end + c.blend_fraction * p.duration_s;
    expect_continuous(jump_at(tr, blend_end), "blend end");
    expect_continuous(jump_at(tr, end + 0.5 * (blend_end - end)), "inside blend");
    expect_continuous(jump_at(tr, tr.newest_knot_time(60)), "interior knot");
    start = end;
  }
}

TEST(Trajectory, BlendChangesTheCycleSmoothlyNotByAJump) {
  // A new cycle 2 cm higher: without the blend the position would jump by 2 cm.
  LiftTrajectory tr(config());
  tr.push(test::make_prediction(0, 1.0), 0.0);
  tr.sample(0.99);
  const double H = 1.75;
  tr.push(test::make_prediction(1, 1.0, H, 0.55 + 0.02 / H), 1.0);
  double max_step = 0.0, prev = tr.sample(0.99).z;  // from before the cycle boundary
  for (int k = 1; k <= 1010; ++k) {
    const double z = tr.sample(0.99 + k * 1e-3).z;
    max_step = std::max(max_step, std::fabs(z - prev));
    prev = z;
  }
  // Quintic smoothstep over 0.3 s: peak blend speed 1.875 * 0.02 / 0.3 = 0.125 m/s,
  // on top of the cycle's own 0.13 m/s: < 0.3 mm per 1 ms tick.
  EXPECT_LT(max_step, 3e-4);
  EXPECT_NEAR(tr.sample(2.0).z, 0.55 * H + 0.02 + 0.474 + 0.012 * H, 1e-9);  // new cycle in full
}

TEST(Trajectory, LatePredictionRepeatsTheLastCycleAndSaysSo) {
  LiftTrajectory tr(config());
  tr.push(test::make_prediction(0, 1.1), 0.0);
  const auto inside = tr.sample(0.4);
  EXPECT_FALSE(inside.extrapolating);
  const auto late = tr.sample(0.4 + 2 * 1.1);
  EXPECT_TRUE(late.extrapolating);
  EXPECT_NEAR(late.z, inside.z, 1e-12);
  EXPECT_NEAR(late.v, inside.v, 1e-9);
  EXPECT_NEAR(late.a, inside.a, 1e-6);
  expect_continuous(jump_at(tr, 1.1 * 3), "periodic wrap");
  // A prediction that arrives late (its cycle started 0.2 s ago) blends in from
  // now, never rewriting what was already commanded.
  const double now = 3.5;
  const auto before = tr.sample(now);
  tr.push(test::make_prediction(3, 1.1, 1.75, 0.56), 3.3);
  const auto after = tr.sample(now);
  EXPECT_NEAR(after.z, before.z, 1e-12);
  EXPECT_NEAR(after.v, before.v, 1e-12);
  EXPECT_FALSE(tr.sample(now + 0.01).extrapolating);
}

TEST(Trajectory, PushDuringABlendQueuesBehindIt) {
  TrajectoryConfig c = config();
  c.blend_fraction = 1.0;  // blends as long as the cycle: the next push lands inside one
  LiftTrajectory tr(c);
  tr.push(test::make_prediction(0, 1.0), 0.0);
  tr.sample(0.9);
  tr.push(test::make_prediction(1, 1.0, 1.75, 0.56), 1.0);
  tr.sample(1.5);
  tr.push(test::make_prediction(2, 1.0, 1.75, 0.54), 1.6);  // blend 1 runs until 2.0
  expect_continuous(jump_at(tr, 1.6), "queued push time");
  expect_continuous(jump_at(tr, 2.0), "end of first blend, start of queued one");
  expect_continuous(jump_at(tr, 3.0), "end of queued blend");
}

TEST(Trajectory, HeightOffsetChangeIsBumpless) {
  TrajectoryConfig c = config();
  LiftTrajectory tr(c);
  tr.push(test::make_prediction(0, 1.0), 0.0);
  const double t0 = 0.37;
  const auto before = tr.sample(t0);
  tr.set_height_offset(0.07);  // +5 cm
  expect_continuous(jump_at(tr, t0 + 1e-6), "offset change");
  const double t1 = t0 + c.offset_blend_s + 1.0;  // whole cycles later, blend done
  EXPECT_NEAR(tr.sample(t1 + 1.0).z - before.z, 0.05, 1e-9);
  EXPECT_DOUBLE_EQ(tr.height_offset(), 0.07);
}

TEST(Trajectory, RefusedPredictionLeavesTheTrajectoryUnchanged) {
  LiftTrajectory tr(config());
  tr.push(test::make_prediction(0, 1.0), 0.0);
  const auto ref = tr.sample(0.5);
  auto bad = test::make_prediction(1, 1.0);
  bad.height_norm[42] = std::numeric_limits<double>::quiet_NaN();
  try {
    tr.push(bad, 1.0);
    FAIL() << "accepted a NaN prediction";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("height_norm[42]"));
  }
  const auto later = tr.sample(1.5);  // one period later: the old cycle, no blend
  EXPECT_NEAR(later.z, ref.z, 1e-12);
  EXPECT_FALSE(later.blending);
  EXPECT_EQ(later.cycle_index, 0);
}

TEST(Trajectory, RejectsBadConfig) {
  TrajectoryConfig c = config();
  c.harness_stiffness_npm = 0.0;
  try {
    LiftTrajectory tr(c);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("harness_stiffness_npm"));
  }
  c = config();
  c.smoothing_harmonics = 25;  // more harmonics than the smoothing holds
  try {
    LiftTrajectory tr(c);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("smoothing_harmonics (25) must be in [0, 24]"));
  }
  c = config();
  c.blend_fraction = 1.5;
  EXPECT_THROW(LiftTrajectory{c}, Error);
}

}  // namespace
}  // namespace bws::motion
