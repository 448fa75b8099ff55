#pragma once
// How each IMU sits on its segment: a per-sensor configuration, not a
// hard-coded convention. The nominal mounting is what the protocol sheet says
// ("thigh sensor on the lateral side, case z pointing outward"); the standing
// calibration measures the exact sensor-to-segment rotation, and uses the
// nominal one only to take the heading from the pelvis sensor and to flag a
// sensor that sits far from where the sheet says (swapped or upside down).
//
// A mounting is written as three signed segment axes: the segment-frame
// directions of the sensor's x, y and z axes, e.g. "+z,-y,+x" (sensor x along
// the segment's up axis, sensor y backward, sensor z to the right). The triple
// must be right-handed.

#include "core/types.hpp"

#include <Eigen/Geometry>
#include <array>
#include <string>

namespace bws {

struct SensorMounting {
  // R_SB: maps segment-frame coordinates to sensor-frame coordinates, so that
  // q_WB = q_WS * q_SB for a sensor-to-world orientation q_WS.
  Eigen::Quaterniond q_sb = Eigen::Quaterniond::Identity();
};

struct MountingConfig {
  std::array<SensorMounting, kNumSegments> sensor{};  // index with index(Segment)

  // The layout this project assumes by default (docs/conventions.md): waist
  // sensor on the sacrum with z pointing backward; thigh and shank sensors on
  // the lateral side with z pointing outward, so the left and right thigh
  // z-axes point opposite ways, as in the paper.
  static MountingConfig paper_default();
};

// Parses "+z,-y,+x" (see above). Throws bws::Error naming the text if it is not
// three distinct signed axes forming a right-handed frame.
SensorMounting parse_mounting(const std::string& axes);
std::string format_mounting(const SensorMounting& m);  // inverse, for nominal axis-aligned mountings

}  // namespace bws
