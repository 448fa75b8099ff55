#pragma once
// Test-only synthetic gait: smooth periodic hip/knee curves composed into
// segment orientations with bws::joint_rotation, then seen through sensors
// with a known mounting. Lets the kinematics tests run without the virtual
// walker and with exactly known truth (hip-peak times are analytic).

#include "core/mounting.hpp"
#include "core/rng.hpp"
#include "core/rotation.hpp"
#include "core/types.hpp"

#include <cmath>
#include <vector>

namespace bws::kinematics::test {

struct SyntheticGait {
  double rate_hz = 100.0;
  double stand_s = 3.0;
  double walk_s = 20.0;
  double stride_s = 1.1;
  double heading_rad = 0.3;     // walking direction relative to world y
  double noise_deg = 0.0;       // per-sample total-angle noise (isotropic)
  LegAngles standing_offset{};  // pose while standing (fades in the first stride)
  std::array<Eigen::Quaterniond, kNumSegments> q_sb_true = identity();
  uint64_t seed = 1;

  static std::array<Eigen::Quaterniond, kNumSegments> identity() {
    std::array<Eigen::Quaterniond, kNumSegments> a;
    for (auto& q : a) q = Eigen::Quaterniond::Identity();
    return a;
  }
  // Hip flexion peaks at phase 0.87 of each stride (right), 0.37 (left).
  static constexpr double kHipPeakPhase = 0.87;

  static LegAngles angles_at(double phase_r) {
    LegAngles a;
    for (Side side : kSides) {
      const double ph = phase_r + (side == Side::Left ? 0.5 : 0.0);
      const double w = 2 * kPi * ph;
      const int k = index(side);
      a.hip[k].flexion = rad(10.0 + 20.0 * std::cos(w - 2 * kPi * kHipPeakPhase));
      a.hip[k].adduction = rad(3.0 * std::sin(w));
      a.hip[k].rotation = rad(2.0 * std::cos(w));
      a.knee[k].flexion = rad(30.0 - 27.0 * std::cos(w - 2 * kPi * 0.72) + 6.0 * std::sin(2 * w));
    }
    return a;
  }

  struct Sample {
    double t;
    LegAngles truth;
    std::array<Eigen::Quaterniond, kNumSegments> q_wb;
    ImuFrame frame;
  };

  std::vector<Sample> generate() const {
    Rng rng(seed);
    std::vector<Sample> out;
    const long n = std::lround((stand_s + walk_s) * rate_hz);
    for (long i = 0; i < n; ++i) {
      Sample s;
      s.t = i / rate_hz;
      const double tw = s.t - stand_s;
      LegAngles a;
      if (tw < 0) {
        a = standing_offset;
      } else {
        // Blend from the standing pose into the walking curves over a stride.
        const double u = std::min(1.0, tw / stride_s), blend = u * u * (3 - 2 * u);
        const LegAngles g = angles_at(tw / stride_s);
        for (int k = 0; k < 2; ++k) {
          auto mix = [&](double st, double wv) { return st + blend * (wv - st); };
          a.hip[k] = {mix(standing_offset.hip[k].flexion, g.hip[k].flexion),
                      mix(standing_offset.hip[k].adduction, g.hip[k].adduction),
                      mix(standing_offset.hip[k].rotation, g.hip[k].rotation)};
          a.knee[k] = {mix(standing_offset.knee[k].flexion, g.knee[k].flexion),
                       mix(standing_offset.knee[k].adduction, g.knee[k].adduction),
                       mix(standing_offset.knee[k].rotation, g.knee[k].rotation)};
        }
      }
      s.truth = a;
      const double tilt = tw < 0 ? 0.0 : rad(2.0) * std::sin(4 * kPi * tw / stride_s);
      const Eigen::Quaterniond qp(Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()));
      s.q_wb[index(Segment::Pelvis)] = qp;
      for (Side side : kSides) {
        const Eigen::Quaterniond qt = qp * Eigen::Quaterniond(joint_rotation(Joint::Hip, side, a.hip[index(side)]));
        s.q_wb[index(thigh(side))] = qt;
        s.q_wb[index(shank(side))] = qt * Eigen::Quaterniond(joint_rotation(Joint::Knee, side, a.knee[index(side)]));
      }
      s.frame.t_s = s.t;
      for (int k = 0; k < kNumSegments; ++k) {
        Eigen::Quaterniond q = s.q_wb[k] * q_sb_true[k].conjugate();
        if (noise_deg > 0) {
          const double sd = rad(noise_deg) / std::sqrt(3.0);
          q = q * quat_from_rotvec(Eigen::Vector3d(rng.normal(0, sd), rng.normal(0, sd), rng.normal(0, sd)));
        }
        s.frame.q_ws[k] = q.normalized();
        s.frame.valid[k] = true;
      }
      out.push_back(s);
    }
    return out;
  }

  std::vector<ImuFrame> frames() const {
    std::vector<ImuFrame> f;
    for (const auto& s : generate()) f.push_back(s.frame);
    return f;
  }

  // True right/left hip-peak times after the blend-in stride.
  std::vector<double> hip_peaks(Side side) const {
    std::vector<double> t;
    const double off = side == Side::Right ? kHipPeakPhase : kHipPeakPhase - 0.5;
    for (int k = 1;; ++k) {
      const double tp = stand_s + (k + off) * stride_s;
      if (tp > stand_s + walk_s - 0.5) break;
      t.push_back(tp);
    }
    return t;
  }
};

// Mounting misalignment: a rotation of angle_deg about a random axis per sensor.
inline std::array<Eigen::Quaterniond, kNumSegments> misaligned(const MountingConfig& nominal, double angle_deg,
                                                               uint64_t seed) {
  Rng rng(seed);
  std::array<Eigen::Quaterniond, kNumSegments> q;
  for (int k = 0; k < kNumSegments; ++k) {
    Eigen::Vector3d axis(rng.normal(), rng.normal(), rng.normal());
    axis.normalize();
    q[k] = nominal.sensor[k].q_sb * quat_from_rotvec(rad(angle_deg) * axis);
  }
  return q;
}

}  // namespace bws::kinematics::test
