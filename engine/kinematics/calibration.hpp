#pragma once
// Static (standing) sensor-to-segment calibration, paper eq. (1):
//   q_SB = q_WS(stand)^-1 * q_WH
// where q_WS(stand) is the sensor's mean orientation over a still window and
// q_WH the standing segment frame: z against gravity, x to the subject's right,
// y forward. Every segment shares q_WH (neutral standing pose). Its heading
// comes from the pelvis sensor's nominal mounting, or from the walking
// direction (the thighs' functional flexion axis) when a walking window is
// given, which needs no knowledge of how the pelvis sensor was strapped on.
//
// Inputs : frames (sensor-to-world, world z up), a standing window [t0, t1),
//          nominal mountings, optionally a walking window.
// Outputs: Calibration: q_sb per segment, heading, warnings (a sensor whose
//          measured mounting is far from its nominal: swapped or upside down).
// Errors : bws::Error for a too-short window, a sensor with no valid sample in
//          it, or a subject who moved (names sensor, time and the rate/spread).

#include "core/mounting.hpp"
#include "core/types.hpp"
#include "kinematics/recording.hpp"

#include <optional>
#include <string>
#include <vector>

namespace bws::kinematics {

struct TimeWindow {
  double t0 = 0.0;  // [s], inclusive
  double t1 = 0.0;  // [s], exclusive
  bool contains(double t) const { return t >= t0 && t < t1; }
};

struct CalibrationOptions {
  double min_duration_s = 1.0;      // shorter standing windows are refused
  double max_rate_rad_s = 0.2;      // any sensor turning faster: subject moved
  double max_spread_deg = 3.0;      // any sample further from the mean: subject moved
  double mounting_warn_deg = 45.0;  // measured vs nominal mounting beyond this: warning
};

struct Calibration {
  std::array<Eigen::Quaterniond, kNumSegments> q_sb{};  // sensor-to-segment, q_WB = q_WS * q_SB
  double heading_rad = 0.0;  // standing frame H = Rz(heading) in the world frame
  TimeWindow window;
  std::vector<std::string> warnings;
};

// Mean orientation of unit quaternions (Markley et al. 2007 eigenvector
// method: the dominant eigenvector of sum q q^T, insensitive to sign flips).
Eigen::Quaterniond average_quaternion(const std::vector<Eigen::Quaterniond>& qs);

// Angular rate of a sensor between two samples [rad/s], from the relative rotation.
double angular_rate(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double dt);

// Stillness is judged over this baseline, not between neighbouring samples:
// 0.5 deg of white orientation noise alone is ~1 rad/s sample to sample but
// ~0.05 rad/s over 0.25 s, while a real movement shows on both.
inline constexpr double kRateBaselineS = 0.25;

// First window of at least min_duration_s in which every worn sensor has a
// valid sample at every row and turns slower than max_rate_rad_s (over
// kRateBaselineS); nullopt if none.
std::optional<TimeWindow> find_still_window(const std::vector<ImuFrame>& frames, double min_duration_s = 2.0,
                                            double max_rate_rad_s = 0.2, const SensorSet& worn = kAllSensors);

// Heading of the standing frame from the pelvis sensor's nominal mounting.
double heading_from_pelvis(const Eigen::Quaterniond& q_ws_pelvis, const MountingConfig& nominal);

// Heading from walking: the knees' functional flexion axis (dominant axis of
// the shank's rotation relative to the thigh, in the thigh sensor frame),
// mapped to the world with the standing orientation and projected
// horizontally, averaged over the legs worn (both, or the one of a one-leg
// recording); its sign chosen so that the knee is flexed on average. Throws
// if the knees barely move in the walking window.
double heading_from_walking(const std::vector<ImuFrame>& frames, const TimeWindow& standing,
                            const TimeWindow& walking, const SensorSet& worn = kAllSensors);
// The same with the standing pose taken from another recording (a static
// trial): only the sensors' rotations relative to each other come from the
// walking frames, so its world frame may differ from the standing one's.
double heading_from_walking(const std::vector<ImuFrame>& standing_frames, const TimeWindow& standing,
                            const std::vector<ImuFrame>& walking_frames, const TimeWindow& walking,
                            const SensorSet& worn = kAllSensors);

// Eq. (1). source names the recording in messages. heading_rad, when given,
// replaces the pelvis-mounting heading. A sensor not worn is not calibrated
// (its q_sb stays the identity; its samples are all invalid anyway).
Calibration calibrate_static(const std::vector<ImuFrame>& frames, const TimeWindow& window,
                             const MountingConfig& nominal, const CalibrationOptions& opt = {},
                             std::optional<double> heading_rad = std::nullopt,
                             const std::string& source = "recording", const SensorSet& worn = kAllSensors);

}  // namespace bws::kinematics
