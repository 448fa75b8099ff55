#pragma once
// Functional calibration (Ceres): refines the static sensor-to-segment
// rotations from a short walking window, for misalignment a standing pose
// cannot reveal (a thigh/shank standing externally rotated, a heading error
// of the leg sensors). The knee behaves like a hinge in walking, so with the
// right segment frames the knee's ab/adduction and rotation stay near zero.
//
// Unknowns : a small rotation delta_k (angle-axis, segment frame) per leg
//            segment, q_SB'(k) = q_SB(k) * Exp(delta_k).
// Cost     : mean over samples of the knee's off-hinge components
//            (R_knee(2,0) = -sin(adduction), R_knee(1,0) ~ sin(rotation)) over
//            hinge_sd, plus a prior |delta_k| / prior_sd toward the static
//            calibration. Solved with Ceres (AutoDiff, dense QR).
// Limits   : a rotation of thigh and shank together about the knee axis (a
//            knee flexed while standing, a thigh pitched) does not change the
//            hinge cost and is left to the prior, i.e. unchanged. The pelvis
//            sensor is not refined (no hinge joint constrains it).

#include "kinematics/calibration.hpp"

#include <array>
#include <vector>

namespace bws::kinematics {

struct FunctionalCalibrationOptions {
  double hinge_sd_deg = 2.0;    // expected knee ab/ad and rotation spread in gait
  double prior_sd_deg = 10.0;   // how far from the static result corrections may go
  int max_samples = 800;        // walking window is subsampled evenly to at most this
  int max_iterations = 100;
};

struct FunctionalCalibrationResult {
  std::array<Eigen::Quaterniond, kNumSegments> q_sb{};
  std::array<double, kNumSegments> correction_deg{};  // |delta| per segment (pelvis 0)
  double rms_off_hinge_before_deg = 0.0;  // RMS knee ab/ad and rotation residual
  double rms_off_hinge_after_deg = 0.0;
  int n_samples = 0;
  bool converged = false;
};

// Refines the legs worn (both, or the one of a one-leg recording). Throws
// bws::Error if fewer than 50 walking samples have all their sensors valid.
FunctionalCalibrationResult calibrate_functional(const std::vector<ImuFrame>& frames, const TimeWindow& walking,
                                                 const std::array<Eigen::Quaterniond, kNumSegments>& q_sb_static,
                                                 const FunctionalCalibrationOptions& opt = {},
                                                 const SensorSet& worn = kAllSensors);

}  // namespace bws::kinematics
