#pragma once
// A recording of the five VCHA sensors as read from a file, with the checks
// every reader shares: per-sample quaternion validity and timestamp sanity.
//
// Inputs : rows of (time, the worn sensors' quaternions) plus the file name and line numbers.
// Outputs: ImuRecording, where an unusable sensor sample has valid = false and
//          a warning naming file, line and sensor; dropped and duplicated
//          samples are reported as warnings; time going backwards throws.

#include "core/types.hpp"

#include <array>
#include <string>
#include <vector>

namespace bws::kinematics {

// Which of the five sensors a recording holds. VCHA follows one leg (the
// non-paretic one), so a recording of the waist and one leg's thigh and shank
// is complete for it; the other leg's angles then stay empty. Every other
// set (a leg with one of its two sensors, no waist, no leg) is refused by
// worn_sensors.
using SensorSet = std::array<bool, kNumSegments>;
inline constexpr SensorSet kAllSensors{true, true, true, true, true};
inline bool leg_worn(const SensorSet& worn, Side side) {
  return worn[index(thigh(side))] && worn[index(shank(side))];
}
// The segments of `worn`, in Segment order.
std::vector<Segment> worn_segments(const SensorSet& worn);

// The sensor set of a file, from which sensors it has (`has`) and what it
// calls them (`names`: the column, option or file that holds each). Throws
// bws::Error, naming source:line and the sensor, for a set worn_sensors
// refuses (above).
SensorSet worn_sensors(const SensorSet& has, const std::array<std::string, kNumSegments>& names,
                       const std::string& source, long line);

struct ImuRecording {
  std::string source;                 // file name used in messages
  std::vector<ImuFrame> frames;       // one per data row, in file order
  std::vector<long> line;             // file line of each frame (1-based)
  std::vector<std::string> warnings;  // flagged samples, gaps, duplicates
  // Why the frames span what they do when one sensor's file limits them
  // (it starts late or ends early): also added to any error about the
  // recording's time range, which it explains.
  std::vector<std::string> span_limits;
  double rate_hz = 0.0;               // nominal rate from the median time step
  SensorSet worn = kAllSensors;       // an unworn sensor's samples are all invalid
};

// A quaternion further than this from unit norm is flagged, not normalised:
// files hold 6+ decimals, so a genuine orientation is within ~1e-5 of unit.
inline constexpr double kUnitNormTolerance = 1e-3;

// Checks one quaternion read from source:line for sensor seg. Returns true and
// normalises q when it is usable; otherwise appends a warning and returns false.
bool accept_quaternion(Eigen::Quaterniond& q, const std::string& source, long line, Segment seg,
                       std::vector<std::string>& warnings);

// Timestamp checks over the whole recording: throws bws::Error naming the line
// when time goes backwards; flags duplicated timestamps (the repeated row is
// made invalid) and reports gaps of more than 1.5 nominal steps as dropped
// samples. Also sets rate_hz. Throws if there are fewer rows than needed: a
// recording to compute angles from needs two; a standing pose may be one
// frame (OpenSense's placement file), and then rate_hz stays 0.
enum class FramesNeeded { AtLeastTwo, AtLeastOne };
void check_timing(ImuRecording& rec, FramesNeeded needed = FramesNeeded::AtLeastTwo);

}  // namespace bws::kinematics
