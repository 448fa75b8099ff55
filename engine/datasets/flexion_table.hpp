#pragma once
// Hip and knee flexion of one side over time, from any file of joint angles
// the project reads (`bws estimate`, `bws dataset from-kinematics`):
//
//  - `time_s,hip_flexion_deg,knee_flexion_deg` (one side, `bws estimate`'s
//    own input);
//  - a `bws kinematics` output (`time_s`, `hip_flexion_<r|l>_deg`,
//    `knee_flexion_<r|l>_deg`);
//  - an OpenSim .mot / .sto of coordinates (inverse kinematics output, or
//    `bws export --mot`): `time`, `hip_flexion_<r|l>`, `knee_angle_<r|l>`.
//    Degrees or radians as its `inDegrees` line says; a file without that line
//    (the older SIMM layout) is read as degrees when an angle is beyond pi,
//    as radians otherwise (no walking knee stays within 3.14 degrees). The
//    knee's sign follows the model: OpenSim's gait2392 family has knee
//    flexion negative (walking: about -70..0 deg), the Rajagopal model and
//    bws flexion positive. A knee column whose 95th percentile is below
//    +10 deg and whose 5th is below -20 deg is the negative kind and is
//    negated. Each of these choices is reported in `notes`;
//  - a C3D file (name ending .c3d; c3d.hpp) with Plug-in Gait's angle
//    outputs `RHipAngles` / `RKneeAngles` (`LHip...`, `LKnee...`), a
//    "Subject:" prefix allowed: X is flexion, degrees; t = (header first
//    frame - 1 + i) / POINT:RATE, so that times match the lab's frame numbers;
//    a frame where the angle point was not seen is an unusable sample;
//  - the same outputs in a Vicon Nexus text export (nexus_export.hpp: CSV or
//    tab-separated, told by its layout, not its name): the Model Outputs
//    section's RHipAngles / RKneeAngles X (units deg, or rad converted), t =
//    (Frame - 1) / rate as for C3D; an empty cell is an unusable sample.
//
// Flexion positive in the result, degrees, NaN for an unusable sample (an
// empty cell). Errors name the file and line: a missing or repeated column,
// a cell that is not a number, a time that does not increase, an angle
// outside -180..180 degrees, fewer than two samples.

#include "core/types.hpp"

#include <string>
#include <vector>

namespace bws::datasets {

struct FlexionSeries {
  std::string path;
  std::string time_column, hip_column, knee_column;  // as named in the file
  std::vector<double> t_s, hip_deg, knee_deg;
  std::vector<std::string> notes;  // how units and signs were read (for the user)
};

FlexionSeries read_flexion(const std::string& path, Side side);

}  // namespace bws::datasets
