#include "kinematics/angles.hpp"

#include "core/rotation.hpp"

namespace bws::kinematics {

JointAngleEstimator::JointAngleEstimator(const std::array<Eigen::Quaterniond, kNumSegments>& q_sb) : q_sb_(q_sb) {
  for (auto& q : q_sb_) q.normalize();
}

void JointAngleEstimator::compute(const ImuFrame& f, AngleSample& out) const {
  out.t_s = f.t_s;
  for (int k = 0; k < kNumSegments; ++k) {
    out.segment_valid[k] = f.valid[k];
    out.q_wb[k] = f.q_ws[k] * q_sb_[k];
  }
  const int p = index(Segment::Pelvis);
  for (Side side : kSides) {
    const int s = index(side), th = index(thigh(side)), sh = index(shank(side));
    out.hip_valid[s] = f.valid[p] && f.valid[th];
    out.knee_valid[s] = f.valid[th] && f.valid[sh];
    // Eq. (2)-(3): R_J = R_WP^T R_WD, then eq. (5)-(8) in joint_angles().
    out.angles.hip[s] = out.hip_valid[s]
                            ? joint_angles(Joint::Hip, side, (out.q_wb[p].conjugate() * out.q_wb[th]).toRotationMatrix())
                            : JointAngles{};
    out.angles.knee[s] = out.knee_valid[s]
                             ? joint_angles(Joint::Knee, side, (out.q_wb[th].conjugate() * out.q_wb[sh]).toRotationMatrix())
                             : JointAngles{};
  }
}

}  // namespace bws::kinematics
