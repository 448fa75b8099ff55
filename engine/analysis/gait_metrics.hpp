#pragma once
// The computations behind each metric of a condition, on plain time series
// (session_data.hpp), free of the log and the manifest so that each rule can
// be stated and tested on its own (definitions: docs/analysis.md).

#include <vector>

#include "analysis/session_data.hpp"

namespace bws::analysis {

// Mean and sample SD (n - 1) of the finite values; NaN values are left out.
MeanSd mean_sd(const std::vector<double>& values);

// Point-wise mean ± SD of cycle curves; n = 0 and NaN arrays for no cycles.
Curve curve_of(const std::vector<std::array<double, kCurvePoints>>& cycles);

// One stride of one leg: heel strike, the first toe-off after it, the next heel strike.
struct Stride {
  double heel_strike_s = 0.0, toe_off_s = 0.0, end_s = 0.0;
  double duration() const { return end_s - heel_strike_s; }
  double stance_pct() const { return 100.0 * (toe_off_s - heel_strike_s) / duration(); }
};

// Every heel-strike-to-heel-strike interval that holds a toe-off; one without
// (an event lost to damage) is left out rather than merged.
std::vector<Stride> strides(const EventTimes& events);

// Insole events of one side from BWS_FOOT stance[side]: heel strike at the
// first sample in contact, toe-off at the first sample out of contact.
EventTimes insole_events(const std::vector<FootSample>& foot, int side);

// Stance sub-phases of a stride against the other leg's events: contralateral
// toe-off and heel strike, both inside this leg's stance. False when the
// other leg's events do not fall that way (e.g. a flight or a missed event).
struct SubPhases {
  double contra_toe_off_s = 0.0, contra_heel_strike_s = 0.0;
  double loading_response_pct = 0.0, single_support_pct = 0.0, pre_swing_pct = 0.0;
};
bool sub_phases(const Stride& stride, const EventTimes& contralateral, SubPhases& out);

// Knee flexion velocity of one side [deg/s] by central difference of
// consecutive valid BWS_JOINTS samples (at most 25 ms apart across the pair).
std::vector<TimeValue> knee_velocity(const std::vector<JointSample>& joints, int side);

// Mean of the samples with t in [from, to); NaN when there are none.
double mean_in(const std::vector<TimeValue>& series, double from, double to);

// max - min of one side's hip (hip = true) or knee flexion over the valid
// samples with t in [from, to]; NaN when fewer than 3 samples.
double flexion_range(const std::vector<JointSample>& joints, int side, bool hip, double from, double to);

// Linear interpolation at t; NaN outside the series or across a gap > 50 ms.
double interpolate(const std::vector<TimeValue>& series, double t);

}  // namespace bws::analysis
