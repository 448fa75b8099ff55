#pragma once
// The whole offline pipeline behind `bws kinematics FILE --out OUT.csv
// [--calibration-window START:END]`: read, calibrate, compute angles, segment,
// write one output row per input sample. The CLI parsing lives in engine/app.
//
// Output CSV (fixed interface, evaluation tools depend on it): header begins
//   time_s,hip_flexion_r_deg,knee_flexion_r_deg,hip_flexion_l_deg,knee_flexion_l_deg,cycle_r,cycle_l
// followed by hip/knee ab/adduction and rotation per side (deg) and `events`
// (the gait events whose time falls in [t_row, t_next_row), ';'-separated,
// e.g. hip_peak_r). A joint whose sensors are invalid in a row has empty
// fields. cycle_* is the hip-peak cycle index at the row's time, -1 before the
// first hip-flexion peak.

#include "core/error.hpp"
#include "core/mounting.hpp"
#include "kinematics/angles.hpp"
#include "kinematics/calibration.hpp"
#include "kinematics/functional_calibration.hpp"
#include "kinematics/recording.hpp"
#include "kinematics/segmentation.hpp"

#include <optional>
#include <string>
#include <vector>

namespace bws::kinematics {

struct KinematicsOptions {
  std::optional<TimeWindow> calibration_window;  // default: first still window
  double auto_window_min_s = 2.0;                // auto window: at least this long
  double auto_window_max_rate_rad_s = 0.2;       // ... with every sensor slower than this
  MountingConfig nominal = MountingConfig::paper_default();
  CalibrationOptions calibration;
  bool heading_from_walking = true;   // fall back to the pelvis mounting if the walk is too short
  bool functional_calibration = false;
  SegmenterOptions segmenter;
};

struct KinematicsResult {
  Calibration calibration;
  std::string calibration_source;  // the recording the standing window is in
  bool window_found_automatically = false;
  bool window_is_whole_standing_file = false;  // a standing file shorter than the auto window
  std::string heading_source;  // "walking direction" or "pelvis sensor mounting"
  std::optional<FunctionalCalibrationResult> functional;
  std::vector<AngleSample> samples;  // one per input frame
  SegmentationResult segmentation;
  std::vector<std::string> warnings;  // reader + calibration warnings
};

// No still stretch to calibrate on (the caller may point to a standing recording).
class NoCalibrationWindow : public Error {
 public:
  using Error::Error;
};

// Runs the pipeline on a recording already read, calibrating on its own
// standing window. Throws bws::Error (naming the recording) when no
// calibration window is found or calibration refuses.
KinematicsResult process_recording(const ImuRecording& rec, const KinematicsOptions& opt = {});

// The same with the standing calibration taken from another recording of the
// same sensors, strapped on as they were: a static trial, or OpenSense's
// placement file (one frame). rec then needs no still stretch of its own.
// The standing window is opt.calibration_window in standing's time, else its
// first still window, else (a file shorter than auto_window_min_s) all of it,
// still checked for stillness. Joint angles depend only on the sensors'
// orientations relative to each other, so the two recordings' world frames
// may differ (both z up): a gait lab's clip re-expressed in its motion-capture
// world calibrates on the standing part of the raw export.
KinematicsResult process_recording(const ImuRecording& rec, const KinematicsOptions& opt,
                                   const ImuRecording& standing);

// Writes the output CSV described above.
void write_angles_csv(const std::string& path, const KinematicsResult& r);

// read_imu_file + process_recording + write_angles_csv.
KinematicsResult run_kinematics_file(const std::string& in_path, const std::string& out_csv,
                                     const KinematicsOptions& opt = {});

}  // namespace bws::kinematics
