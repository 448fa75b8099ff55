// Quaternion -> matrix (paper eq. 4) and the ZYX joint-angle decomposition
// (eq. 5-8): round trips over the whole gait range and near the singularity.
#include "core/rng.hpp"
#include "core/rotation.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace bws;

TEST(Rotation, QuaternionToMatrixMatchesClosedForm) {
  // Eq. (4) written out for a unit quaternion q = (w, x, y, z).
  const Eigen::Quaterniond q = quat_wxyz(0.7, 0.1, -0.5, 0.5).normalized();
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  Eigen::Matrix3d R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
       2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
       2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  EXPECT_LT((q.toRotationMatrix() - R).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Rotation, EulerRoundTripOverGaitRange) {
  Rng rng(11);
  for (int i = 0; i < 20000; ++i) {
    const EulerZYX e{rng.uniform(-kPi, kPi), rng.uniform(-1.5, 1.5), rng.uniform(-kPi, kPi)};
    const EulerZYX back = euler_zyx_from_rotation(rotation_from_euler_zyx(e));
    ASSERT_NEAR(back.x, e.x, 1e-9) << i;
    ASSERT_NEAR(back.y, e.y, 1e-9) << i;
    ASSERT_NEAR(back.z, e.z, 1e-9) << i;
  }
}

TEST(Rotation, NearSingularPoseStaysAValidFactorisation) {
  // Within 1e-4 rad of gimbal lock the angles are ill-conditioned, but the
  // product must still reproduce the rotation, and nothing may be NaN.
  for (double y : {kPi / 2 - 1e-4, kPi / 2 - 1e-8, kPi / 2, -kPi / 2, -kPi / 2 + 1e-10}) {
    for (double x : {-2.0, 0.0, 0.3, 2.9}) {
      const Eigen::Matrix3d R = rotation_from_euler_zyx({x, y, 0.4});
      const EulerZYX e = euler_zyx_from_rotation(R);
      ASSERT_TRUE(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.z));
      EXPECT_LT((rotation_from_euler_zyx(e) - R).cwiseAbs().maxCoeff(), 1e-6) << "y=" << y << " x=" << x;
    }
  }
}

TEST(Rotation, AnatomicalSignsPerSide) {
  // Hip flexion swings the thigh's distal end forward (+y); knee flexion swings
  // the shank's distal end backward; adduction moves the distal end medially.
  const Eigen::Vector3d down(0, 0, -1);
  for (Side s : kSides) {
    const Eigen::Vector3d hip_flex = joint_rotation(Joint::Hip, s, {rad(30), 0, 0}) * down;
    EXPECT_GT(hip_flex.y(), 0.4);
    const Eigen::Vector3d knee_flex = joint_rotation(Joint::Knee, s, {rad(30), 0, 0}) * down;
    EXPECT_LT(knee_flex.y(), -0.4);
    const Eigen::Vector3d add = joint_rotation(Joint::Hip, s, {0, rad(10), 0}) * down;
    const double medial = s == Side::Right ? -1.0 : 1.0;  // medial of the right leg is -x
    EXPECT_GT(medial * add.x(), 0.1);
    // Internal rotation turns the anterior axis toward medial.
    const Eigen::Vector3d fwd = joint_rotation(Joint::Hip, s, {0, 0, rad(10)}) * Eigen::Vector3d::UnitY();
    EXPECT_GT(medial * fwd.x(), 0.1);
  }
}

TEST(Rotation, JointAnglesRoundTripBothSides) {
  Rng rng(5);
  for (int i = 0; i < 5000; ++i) {
    const JointAngles a{rng.uniform(-1.2, 2.0), rng.uniform(-0.6, 0.6), rng.uniform(-0.8, 0.8)};
    for (Joint j : {Joint::Hip, Joint::Knee}) {
      for (Side s : kSides) {
        const JointAngles b = joint_angles(j, s, joint_rotation(j, s, a));
        ASSERT_NEAR(a.flexion, b.flexion, 1e-9);
        ASSERT_NEAR(a.adduction, b.adduction, 1e-9);
        ASSERT_NEAR(a.rotation, b.rotation, 1e-9);
      }
    }
  }
}

TEST(Rotation, RotvecAndAngleBetween) {
  const Eigen::Vector3d v(0.01, -0.02, 0.005);
  const Eigen::Quaterniond q = quat_from_rotvec(v);
  EXPECT_NEAR(angle_between(q, Eigen::Quaterniond::Identity()), v.norm(), 1e-12);
  EXPECT_NEAR(angle_between(quat_from_rotvec({1e-14, 0, 0}), Eigen::Quaterniond::Identity()), 1e-14, 1e-15);
  // q and -q are the same orientation.
  Eigen::Quaterniond neg(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_NEAR(angle_between(q, neg), 0.0, 1e-7);
}
