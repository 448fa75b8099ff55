#pragma once
// Gait analysis of one captured session, per condition (DESIGN.md §8; issue 6 §3).
//
// Inputs : a session folder (manifest.json + events.lcmlog) read through
//          capture::LogReader; damaged regions are skipped and listed in
//          SessionAnalysis::issues, never fatal.
// Outputs: SessionAnalysis, per condition: hip/knee range of motion, stance
//          and swing share per side (kinematics and insole), their asymmetry,
//          stance sub-phases, CoM height / body height with the difference of
//          its two peaks, knee angular velocity in mid-stance and pre-swing,
//          estimation error against BWS_TRUTH; cycle-normalised mean ± SD curves
//          for plots; safety transitions. to_json/from_json: the analysis file
//          ("format": "bws-analysis/1") that `bws analyze` and `bws report` share.
// Errors : bws::Error naming the folder/file when the manifest is missing or
//          invalid, or the log cannot be opened.
//
// Conditions are the session's capture segments (manifest "segments"); a
// session without segments is one condition "session" over its walking part.
// A condition's strategy, support ratio, blend and speed are measured from the
// recorded BWS_LIFT_CMD and BWS_TREADMILL inside the segment, not parsed from
// its name, so any protocol's segments are classified the same way.

#include <array>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace bws::analysis {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kCurvePoints = 100;  // % of the gait cycle, hip peak to hip peak

struct MeanSd {
  double mean = kNaN;
  double sd = kNaN;  // sample SD (n - 1); NaN for n < 2
  int n = 0;         // number of cycles (or values) behind it
};

// Mean ± SD over cycles at each of the 100 cycle points.
struct Curve {
  std::array<double, kCurvePoints> mean{};
  std::array<double, kCurvePoints> sd{};
  int n = 0;  // cycles; 0 = no data (arrays then hold NaN)
};

struct SideMetrics {
  int cycles = 0;                       // gait cycles of this side inside the condition
  MeanSd hip_rom_deg, knee_rom_deg;     // flexion range of motion per cycle
  MeanSd stance_pct_kinematics;         // from BWS_GAIT_CYCLE (heel strike / toe off)
  MeanSd swing_pct_kinematics;
  MeanSd stance_pct_insole;             // from BWS_FOOT stance[] over the same cycles
  MeanSd swing_pct_insole;
  // Stance sub-phases from the insoles, % of the cycle: initial double support
  // (loading response), single support, terminal double support (pre-swing).
  // NaN (n = 0) when the session has no BWS_FOOT channel.
  MeanSd loading_response_pct, single_support_pct, pre_swing_pct;
  MeanSd knee_velocity_midstance_degps;  // mean knee flexion velocity over mid-stance
  MeanSd knee_velocity_preswing_degps;   // ... over pre-swing
  Curve hip_flexion_deg, knee_flexion_deg;
};

struct SafetyTransition {
  double t_s = 0.0;          // session clock
  std::string from, to;      // "normal", "degrade", "hold", "stop"
  std::string cause;         // "imu_stale", "envelope", ... (CAUSE_* in lower case)
  std::string text;
};

struct Condition {
  std::string name;            // capture segment name
  std::string phase;           // protocol phase it was captured in
  double start_s = 0.0, end_s = 0.0;
  std::string strategy;        // "constant", "vcha", "blend", "none" (no lift), from BWS_LIFT_CMD
  double beta = kNaN;          // mean blend in the segment [0, 1]
  double support_ratio = kNaN; // mean constant-BWS ratio
  double speed_mps = kNaN;     // mean actual belt speed (BWS_TREADMILL)
  std::array<SideMetrics, 2> side;  // [0] right, [1] left
  // Asymmetry of stance share, kinematics / insole:
  // 100 * |paretic - non-paretic| / (0.5 (paretic + non-paretic)) [%]
  MeanSd stance_asymmetry_pct_kinematics, stance_asymmetry_pct_insole;
  // CoM height / body height (BWS_TRUTH com_height_m; absent on real data:
  // n = 0), over the non-paretic side's cycles; the two peaks of each cycle
  // and their difference (first peak minus second) [1].
  Curve com_height_norm;
  MeanSd com_peak_difference_norm;
  MeanSd com_range_mm;               // max - min per cycle
  // Estimation against the truth over the predicted cycles in the segment.
  MeanSd estimation_rmse_mm;         // per predicted cycle
  double estimation_max_error_mm = kNaN;
  int predictions = 0;
  std::vector<SafetyTransition> safety;  // transitions inside the segment
};

struct SessionAnalysis {
  std::string session_id;
  std::string session_dir;
  std::string subject;          // pseudonym (never a name)
  std::string paretic_side;     // "right", "left", "none"
  std::string lovett;           // "III", "IV", "" when unknown
  double body_height_m = kNaN;
  double mass_kg = kNaN;
  std::string protocol;         // path as recorded, "" for bws simulate
  std::string outcome;
  std::vector<Condition> conditions;
  std::vector<SafetyTransition> safety;  // every transition in the session
  std::vector<std::string> issues;       // log damage and data gaps, one line each
};

struct AnalysisOptions {
  bool include_curves = true;  // false: skip the 100-point curves (smaller analysis files)
};

SessionAnalysis analyze_session(const std::string& session_dir, const AnalysisOptions& options = {});

nlohmann::json to_json(const SessionAnalysis& analysis);
// Errors: bws::Error naming `source` and the offending key for a malformed file.
SessionAnalysis session_from_json(const nlohmann::json& j, const std::string& source);

}  // namespace bws::analysis
