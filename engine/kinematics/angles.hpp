#pragma once
// Joint angles from calibrated sensors, paper eq. (2)-(8):
//   q_WB = q_WS * q_SB;  hip = pelvis -> thigh, knee = thigh -> shank;
//   decomposed by bws::joint_angles (the single ZYX definition in core).
//
// Inputs : ImuFrame (sensor-to-world, validity per sensor), q_SB per segment.
// Outputs: AngleSample: segment orientations, angles of both sides, and which
//          joints are usable (a joint needs both of its sensors valid).
// Hot path: compute() does no heap allocation.

#include "core/types.hpp"

#include <array>

namespace bws::kinematics {

struct AngleSample {
  double t_s = 0.0;
  std::array<Eigen::Quaterniond, kNumSegments> q_wb{};  // segment-to-world
  std::array<bool, kNumSegments> segment_valid{};
  LegAngles angles;                 // radians, anatomical signs
  std::array<bool, 2> hip_valid{};  // index(Side)
  std::array<bool, 2> knee_valid{};
};

class JointAngleEstimator {
 public:
  explicit JointAngleEstimator(const std::array<Eigen::Quaterniond, kNumSegments>& q_sb);
  void compute(const ImuFrame& frame, AngleSample& out) const;
  const std::array<Eigen::Quaterniond, kNumSegments>& q_sb() const { return q_sb_; }

 private:
  std::array<Eigen::Quaterniond, kNumSegments> q_sb_;
};

}  // namespace bws::kinematics
