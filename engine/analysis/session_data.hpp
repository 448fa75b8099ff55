#pragma once
// The streams of one session log that the gait analysis needs, read once with
// capture::LogReader into plain time series (session clock, seconds).
//
// Inputs : an events.lcmlog (or any bws LCM log).
// Outputs: SessionData; log damage and undecodable events become `issues`
//          lines (the reader's text, which names the byte offset) and reading
//          goes on. Channels the analysis does not use (BWS_IMU, ...) are
//          skipped without decoding.
// Errors : the log cannot be opened -> bws::Error naming it (from LogReader).

#include <array>
#include <string>
#include <vector>

#include "analysis/session_analysis.hpp"

namespace bws::analysis {

struct JointSample {
  double t_s = 0.0;
  std::array<double, 2> hip_flexion_deg{}, knee_flexion_deg{};  // [0] right, [1] left
  std::array<bool, 2> valid{};
};

struct FootSample {
  double t_s = 0.0;
  std::array<bool, 2> stance{};
};

struct TimeValue {
  double t_s = 0.0;
  double value = 0.0;
};

struct LiftSample {
  double t_s = 0.0;
  int mode = 0;  // lift_command_t::MODE_*
  double beta = 0.0, support_ratio = 0.0;
};

// One BWS_GAIT_CYCLE, the parts the analysis uses.
struct CycleRecord {
  int index = 0;
  double start_s = 0.0, end_s = 0.0;
  std::array<double, kCurvePoints> hip_flexion_deg{}, knee_flexion_deg{};
};

// Heel strikes and toe-offs of one leg, each sorted by event time.
struct EventTimes {
  std::vector<double> heel_strike_s, toe_off_s;
};

struct PredictionRecord {
  int side = 0;
  int cycle_index = 0;  // the predicted cycle of that side
  double duration_s = 0.0;
  double body_height_m = 0.0;
  std::array<double, kCurvePoints> height_norm{};
  std::array<double, kCurvePoints - 1> dt_s{};
};

struct SessionData {
  std::vector<JointSample> joints;   // BWS_JOINTS
  std::vector<FootSample> foot;      // BWS_FOOT
  std::vector<TimeValue> truth_com_m;  // BWS_TRUTH com_height_m
  std::vector<LiftSample> lift;      // BWS_LIFT_CMD
  std::vector<TimeValue> belt_mps;   // BWS_TREADMILL actual_speed_mps
  std::array<std::vector<CycleRecord>, 2> cycles;  // BWS_GAIT_CYCLE per side, by start time
  std::array<EventTimes, 2> events;  // BWS_GAIT_EVENT per side (kinematic detection)
  std::vector<PredictionRecord> predictions;       // BWS_COM_PREDICTION
  std::vector<SafetyTransition> safety;            // BWS_SAFETY state changes
  std::vector<std::string> issues;
};

SessionData read_session_log(const std::string& log_path);

// "normal", "degrade", "hold", "stop" for safety_state_t::STATE_*; "state N" otherwise.
std::string safety_state_name(int state);
// CAUSE_* in lower case ("imu_stale", ...); "cause N" for an unknown value.
std::string safety_cause_name(int cause);

}  // namespace bws::analysis
