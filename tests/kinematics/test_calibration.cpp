// Static calibration, eq. (1): known misalignment recovered; refusal of bad
// windows with messages naming sensor and time; heading from walking.
#include "kinematics/calibration.hpp"
#include "synthetic.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

namespace bws::kinematics {
namespace {

using test::expect_error;

TEST(Calibration, AverageQuaternionIsSignInvariantAndExactForIdenticalInputs) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  Eigen::Quaterniond neg = q;
  neg.coeffs() = -neg.coeffs();
  const Eigen::Quaterniond m = average_quaternion({q, neg, q});
  EXPECT_LT(angle_between(m, q), 1e-12);
  // Symmetric pair of +-0.1 rad about z around q: mean is q.
  const Eigen::Quaterniond a = q * quat_from_rotvec({0, 0, 0.1}), b = q * quat_from_rotvec({0, 0, -0.1});
  EXPECT_LT(angle_between(average_quaternion({a, b}), q), 1e-12);
}

TEST(Calibration, RecoversKnownMisalignment) {
  test::SyntheticGait g;
  g.walk_s = 8;
  g.q_sb_true = test::misaligned(MountingConfig::paper_default(), 5.0, 42);
  const auto frames = g.frames();
  const Calibration cal =
      calibrate_static(frames, {0.5, 2.5}, MountingConfig::paper_default(), {}, g.heading_rad);
  for (int k = 0; k < kNumSegments; ++k) EXPECT_LT(deg(angle_between(cal.q_sb[k], g.q_sb_true[k])), 1e-9) << k;
  EXPECT_TRUE(cal.warnings.empty());
  // Heading from the pelvis sensor's nominal mounting is off by at most the
  // pelvis misalignment (5 deg).
  const Calibration nominal = calibrate_static(frames, {0.5, 2.5}, MountingConfig::paper_default());
  EXPECT_LT(std::abs(deg(nominal.heading_rad - g.heading_rad)), 5.0 + 1e-9);
}

TEST(Calibration, HeadingFromWalkingMatchesTruth) {
  test::SyntheticGait g;
  g.heading_rad = -2.0;  // not near 0, so a sign or axis mix-up shows
  g.noise_deg = 0.5;
  g.q_sb_true = test::misaligned(MountingConfig::paper_default(), 30.0, 7);  // far from nominal
  const auto frames = g.frames();
  const double h = heading_from_walking(frames, {0.5, 2.5}, {4.0, 23.0});
  EXPECT_NEAR(deg(h), deg(g.heading_rad), 1.0);
}

TEST(Calibration, RefusesMovementShortWindowAndMissingSensor) {
  test::SyntheticGait g;
  g.walk_s = 4;
  auto frames = g.frames();
  const auto nominal = MountingConfig::paper_default();
  expect_error([&] { calibrate_static(frames, {2.0, 5.0}, nominal, {}, 0.0, "rec.sto"); },
               {"rec.sto: subject moved during the calibration window: sensor", "at t = ", "rad/s"});
  expect_error([&] { calibrate_static(frames, {1.0, 1.5}, nominal, {}, 0.0, "rec.sto"); },
               {"rec.sto: calibration window [1.000, 1.500) s is 0.500 s long, shorter than the 1.000 s required"});
  for (auto& f : frames) f.valid[index(Segment::ShankL)] = false;
  expect_error([&] { calibrate_static(frames, {0.5, 2.5}, nominal, {}, 0.0, "rec.sto"); },
               {"rec.sto: sensor shank_l has no valid sample in the calibration window [0.500, 2.500) s"});
}

TEST(Calibration, SpreadCheckCatchesASlowShift) {
  // A sensor that creeps 5 deg over the window turns slowly (below the rate
  // limit) but is not still: the orientation-spread check refuses it.
  test::SyntheticGait g;
  g.walk_s = 1;
  auto frames = g.frames();
  for (auto& f : frames)
    f.q_ws[index(Segment::ThighR)] = f.q_ws[index(Segment::ThighR)] * quat_from_rotvec({rad(2.5) * f.t_s, 0, 0});
  expect_error([&] { calibrate_static(frames, {0.0, 3.0}, MountingConfig::paper_default(), {}, 0.0, "r"); },
               {"r: subject moved during the calibration window: sensor thigh_r is", "deg from its mean orientation at t = "});
}

TEST(Calibration, FlagsUpsideDownSensor) {
  test::SyntheticGait g;
  g.walk_s = 1;
  g.q_sb_true = test::SyntheticGait::identity();
  for (int k = 0; k < kNumSegments; ++k) g.q_sb_true[k] = MountingConfig::paper_default().sensor[k].q_sb;
  g.q_sb_true[index(Segment::ShankR)] = g.q_sb_true[index(Segment::ShankR)] * quat_from_rotvec({kPi, 0, 0});
  const Calibration cal = calibrate_static(g.frames(), {0.5, 2.5}, MountingConfig::paper_default(), {}, g.heading_rad);
  ASSERT_EQ(cal.warnings.size(), 1u);
  EXPECT_EQ(cal.warnings[0],
            "sensor shank_r: measured mounting is 180.0 deg from its nominal one (swapped or upside down?)");
}

TEST(Calibration, FindsTheStandingWindowDespiteNoise) {
  test::SyntheticGait g;
  g.walk_s = 5;
  g.noise_deg = 0.5;
  const auto w = find_still_window(g.frames(), 2.0, 0.2);
  ASSERT_TRUE(w.has_value());
  EXPECT_NEAR(w->t0, 0.0, 1e-12);
  EXPECT_GE(w->t1 - w->t0, 2.0 - 1e-9);
  EXPECT_LE(w->t1, g.stand_s + 1e-9);
  // No still stretch of 30 s in a 8 s recording.
  EXPECT_FALSE(find_still_window(g.frames(), 30.0, 0.2).has_value());
}

}  // namespace
}  // namespace bws::kinematics
