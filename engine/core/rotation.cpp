#include "core/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace bws {

Eigen::Matrix3d rotation_from_euler_zyx(const EulerZYX& e) {
  return (Eigen::AngleAxisd(e.z, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(e.y, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(e.x, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

EulerZYX euler_zyx_from_rotation(const Eigen::Matrix3d& R) {
  // R = Rz Ry Rx:  R(2,0) = -sin(y), R(2,1) = cos(y) sin(x), R(2,2) = cos(y) cos(x),
  //               R(1,0) = cos(y) sin(z), R(0,0) = cos(y) cos(z).
  EulerZYX e;
  const double s = std::clamp(-R(2, 0), -1.0, 1.0);
  const double c = std::hypot(R(0, 0), R(1, 0));  // |cos(y)|, >= 0
  e.y = std::atan2(s, c);
  if (c > 1e-9) {
    e.x = std::atan2(R(2, 1), R(2, 2));
    e.z = std::atan2(R(1, 0), R(0, 0));
  } else {
    // Gimbal lock: only x - z (y = +90) or x + z (y = -90) is defined. Put it in x.
    e.z = 0.0;
    e.x = std::atan2(-R(1, 2), R(1, 1));
  }
  return e;
}

Eigen::Matrix3d joint_rotation(Joint joint, Side side, const JointAngles& a) {
  const double mirror = side == Side::Right ? 1.0 : -1.0;
  const double flex_sign = joint == Joint::Hip ? 1.0 : -1.0;
  return rotation_from_euler_zyx({flex_sign * a.flexion, mirror * a.adduction, mirror * a.rotation});
}

JointAngles joint_angles(Joint joint, Side side, const Eigen::Matrix3d& R_pd) {
  const EulerZYX e = euler_zyx_from_rotation(R_pd);
  const double mirror = side == Side::Right ? 1.0 : -1.0;
  const double flex_sign = joint == Joint::Hip ? 1.0 : -1.0;
  return {flex_sign * e.x, mirror * e.y, mirror * e.z};
}

Eigen::Quaterniond quat_from_rotvec(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  if (angle < 1e-12) {
    // First-order expansion keeps tiny noise rotations exact to double precision.
    return Eigen::Quaterniond(1.0, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z()).normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle));
}

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  // atan2 of the relative rotation's vector and scalar parts stays accurate for
  // tiny angles, where acos(|a.b|) loses every digit.
  const Eigen::Quaterniond d = a.normalized().conjugate() * b.normalized();
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

}  // namespace bws
