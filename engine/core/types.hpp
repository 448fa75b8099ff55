#pragma once
// Shared vocabulary of the engine: sides, segments, joints, and the per-sample
// records that flow from the sensors through kinematics.
//
// Frame conventions (used everywhere, see docs/conventions.md):
//   world W    : z up (against gravity), y = treadmill walking direction, x = right.
//   segment B  : z along the segment toward proximal, x to the subject's right,
//                y forward (anterior), when standing upright.
//   sensor S   : whatever the IMU reports; q_WS maps sensor to world.
// Quaternions are Eigen::Quaterniond; on the wire and in files they are w,x,y,z.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>

namespace bws {

enum class Side : uint8_t { Right = 0, Left = 1 };
inline constexpr std::array<Side, 2> kSides{Side::Right, Side::Left};
inline constexpr int index(Side s) { return static_cast<int>(s); }
inline constexpr char side_letter(Side s) { return s == Side::Right ? 'r' : 'l'; }
// The same as text: "r" / "l" in file columns and keys, "right" / "left" in manifests and messages.
inline constexpr const char* side_code(Side s) { return s == Side::Right ? "r" : "l"; }
inline constexpr const char* side_word(Side s) { return s == Side::Right ? "right" : "left"; }

// The five body segments carrying an IMU in the VCHA method (paper §II-A).
enum class Segment : uint8_t { Pelvis = 0, ThighR = 1, ShankR = 2, ThighL = 3, ShankL = 4 };
inline constexpr int kNumSegments = 5;
inline constexpr std::array<Segment, kNumSegments> kSegments{Segment::Pelvis, Segment::ThighR, Segment::ShankR,
                                                             Segment::ThighL, Segment::ShankL};
inline constexpr int index(Segment s) { return static_cast<int>(s); }
inline constexpr Segment thigh(Side s) { return s == Side::Right ? Segment::ThighR : Segment::ThighL; }
inline constexpr Segment shank(Side s) { return s == Side::Right ? Segment::ShankR : Segment::ShankL; }
// Stable lowercase names, used in file columns and messages: pelvis, thigh_r, ...
const char* segment_name(Segment s);

enum class Joint : uint8_t { Hip = 0, Knee = 1 };

// Clinical joint angles in radians. Signs are anatomical and the same on both
// sides: flexion positive, adduction positive, internal rotation positive.
struct JointAngles {
  double flexion = 0.0;
  double adduction = 0.0;
  double rotation = 0.0;
};

// Hip and knee of both sides at one instant. Index with index(Side).
struct LegAngles {
  std::array<JointAngles, 2> hip{};
  std::array<JointAngles, 2> knee{};
};

// Five sensor orientations (sensor-to-world) at one sample time. A sample
// not received (dropped, a sensor not worn) stays the identity, invalid:
// Eigen's default quaternion is uninitialised, and code that multiplies all
// five before checking validity would read it.
struct ImuFrame {
  double t_s = 0.0;                                                   // sample time [s]
  std::array<Eigen::Quaterniond, kNumSegments> q_ws = identities();   // index with index(Segment)
  std::array<bool, kNumSegments> valid{};                             // false: dropped / flagged

  static std::array<Eigen::Quaterniond, kNumSegments> identities() {
    std::array<Eigen::Quaterniond, kNumSegments> q;
    q.fill(Eigen::Quaterniond::Identity());
    return q;
  }
};

}  // namespace bws
