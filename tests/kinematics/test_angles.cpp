// Joint angles through sensors and back (eq. 2-8), and the measured benefit
// of the Ceres functional calibration on a standing pose with offsets.
#include "kinematics/angles.hpp"
#include "kinematics/calibration.hpp"
#include "kinematics/functional_calibration.hpp"
#include "synthetic.hpp"

#include <gtest/gtest.h>

namespace bws::kinematics {
namespace {

struct Rmse {
  double hip_flex = 0, knee_flex = 0, knee_add = 0, knee_rot = 0;
};

Rmse angle_rmse(const std::vector<test::SyntheticGait::Sample>& truth, const std::array<Eigen::Quaterniond, 5>& q_sb,
                double t_from) {
  const JointAngleEstimator est(q_sb);
  AngleSample s;
  Rmse r;
  int n = 0;
  for (const auto& x : truth) {
    if (x.t < t_from) continue;
    est.compute(x.frame, s);
    for (int k = 0; k < 2; ++k) {
      r.hip_flex += std::pow(deg(s.angles.hip[k].flexion - x.truth.hip[k].flexion), 2);
      r.knee_flex += std::pow(deg(s.angles.knee[k].flexion - x.truth.knee[k].flexion), 2);
      r.knee_add += std::pow(deg(s.angles.knee[k].adduction - x.truth.knee[k].adduction), 2);
      r.knee_rot += std::pow(deg(s.angles.knee[k].rotation - x.truth.knee[k].rotation), 2);
      ++n;
    }
  }
  for (double* v : {&r.hip_flex, &r.knee_flex, &r.knee_add, &r.knee_rot}) *v = std::sqrt(*v / n);
  return r;
}

TEST(Angles, RoundTripThroughMisalignedSensors) {
  test::SyntheticGait g;
  g.walk_s = 6;
  g.q_sb_true = test::misaligned(MountingConfig::paper_default(), 5.0, 3);
  const auto truth = g.generate();
  std::vector<ImuFrame> frames;
  for (const auto& x : truth) frames.push_back(x.frame);
  const Calibration cal = calibrate_static(frames, {0.5, 2.5}, MountingConfig::paper_default(), {}, g.heading_rad);
  const Rmse r = angle_rmse(truth, cal.q_sb, 0.0);
  EXPECT_LT(r.hip_flex, 1e-7);
  EXPECT_LT(r.knee_flex, 1e-7);
  EXPECT_LT(r.knee_add, 1e-7);
}

TEST(Angles, InvalidSensorInvalidatesOnlyItsJoints) {
  test::SyntheticGait g;
  g.walk_s = 1;
  ImuFrame f = g.frames()[350];
  f.valid[index(Segment::ThighL)] = false;
  const JointAngleEstimator est(test::SyntheticGait::identity());
  AngleSample s;
  est.compute(f, s);
  EXPECT_TRUE(s.hip_valid[0]);
  EXPECT_TRUE(s.knee_valid[0]);
  EXPECT_FALSE(s.hip_valid[1]);
  EXPECT_FALSE(s.knee_valid[1]);
}

TEST(FunctionalCalibration, ReducesErrorFromExternallyRotatedStandingLegs) {
  test::SyntheticGait g;
  g.walk_s = 15;
  g.noise_deg = 0.5;
  g.q_sb_true = test::misaligned(MountingConfig::paper_default(), 5.0, 11);
  for (int k = 0; k < 2; ++k) g.standing_offset.hip[k].rotation = rad(-8.0);  // feet turned out
  const auto truth = g.generate();
  std::vector<ImuFrame> frames;
  for (const auto& x : truth) frames.push_back(x.frame);
  const Calibration cal = calibrate_static(frames, {0.5, 2.5}, MountingConfig::paper_default(), {}, g.heading_rad);
  const Rmse before = angle_rmse(truth, cal.q_sb, 5.0);
  const FunctionalCalibrationResult fc = calibrate_functional(frames, {5.0, 12.0}, cal.q_sb);
  const Rmse after = angle_rmse(truth, fc.q_sb, 5.0);
  // Static calibration puts the 8 deg into the knee: flexion leaks into
  // ab/adduction and rotation. The hinge cost removes most of it.
  EXPECT_GT(before.knee_add, 2.0);
  EXPECT_LT(after.knee_add, 0.5 * before.knee_add);
  EXPECT_LT(after.knee_rot, 0.5 * before.knee_rot);
  EXPECT_LT(fc.rms_off_hinge_after_deg, fc.rms_off_hinge_before_deg);
  EXPECT_LT(after.knee_flex, before.knee_flex + 0.1);
  EXPECT_TRUE(fc.converged);
  EXPECT_EQ(fc.correction_deg[index(Segment::Pelvis)], 0.0);
  std::printf("functional calibration: knee add RMSE %.2f -> %.2f deg, knee rot %.2f -> %.2f, knee flex %.2f -> %.2f, hip flex %.2f -> %.2f\n",
              before.knee_add, after.knee_add, before.knee_rot, after.knee_rot, before.knee_flex, after.knee_flex,
              before.hip_flex, after.hip_flex);
}

}  // namespace
}  // namespace bws::kinematics
