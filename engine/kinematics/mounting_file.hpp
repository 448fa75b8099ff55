#pragma once
// Per-sensor mounting configuration files: how each IMU sits on its segment
// (core/mounting.hpp), as a JSON object naming all five sensors:
//   { "pelvis": "+x,+z,-y", "thigh_r": "+z,-y,+x", "shank_r": "+z,-y,+x",
//     "thigh_l": "+z,+y,-x", "shank_l": "+z,+y,-x" }
// Each value gives the segment-frame directions of the sensor's x, y, z axes.
// Errors name the file and the key or JSON position.

#include "core/mounting.hpp"

#include <string>

namespace bws::kinematics {

MountingConfig read_mounting_file(const std::string& path);
MountingConfig parse_mounting_json(const std::string& text, const std::string& source);
std::string mounting_json(const MountingConfig& m);  // the inverse, pretty-printed

}  // namespace bws::kinematics
