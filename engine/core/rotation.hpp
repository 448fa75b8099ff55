#pragma once
// Rotation maths shared by the virtual walker (which composes joint angles into
// segment orientations) and kinematics (which decomposes them back), so both
// sides of every test use one definition.
//
// Joint rotation (paper eq. 2-3): R_J = R_WP^T * R_WD, proximal P, distal D
// (hip: pelvis->thigh, knee: thigh->shank).
// Decomposition (paper eq. 5-8): ZYX Euler, R_J = Rz(g) * Ry(b) * Rx(a), with
//   a about the medio-lateral x axis   -> flexion/extension
//   b about the anterior y axis        -> ab/adduction
//   g about the longitudinal z axis    -> internal/external rotation
// Anatomical signs (flexion, adduction, internal rotation positive on both
// sides): hip flexion = a, knee flexion = -a; on the right adduction = b and
// internal rotation = g, on the left both are mirrored (-b, -g).
// The decomposition is singular at b = +-90 deg (gimbal lock), far outside any
// gait; there it returns a finite, valid factorisation with g = 0.

#include "core/types.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace bws {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegPerRad = 180.0 / kPi;
inline constexpr double deg(double rad) { return rad * kDegPerRad; }
inline constexpr double rad(double degrees) { return degrees / kDegPerRad; }

// Euler angles of R = Rz(z) * Ry(y) * Rx(x), radians.
struct EulerZYX {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

Eigen::Matrix3d rotation_from_euler_zyx(const EulerZYX& e);
EulerZYX euler_zyx_from_rotation(const Eigen::Matrix3d& R);

// Anatomical joint angles <-> relative rotation of the distal segment.
Eigen::Matrix3d joint_rotation(Joint joint, Side side, const JointAngles& angles);
JointAngles joint_angles(Joint joint, Side side, const Eigen::Matrix3d& R_pd);

// Quaternion from w,x,y,z storage order, and back.
inline Eigen::Quaterniond quat_wxyz(double w, double x, double y, double z) {
  return Eigen::Quaterniond(w, x, y, z);
}

// Rotation by angle |v| about v/|v| (rotation vector / axis-angle), stable at 0.
Eigen::Quaterniond quat_from_rotvec(const Eigen::Vector3d& v);
// Smallest rotation angle [rad, 0..pi] between two orientations.
double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace bws
