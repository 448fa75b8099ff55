#pragma once
// From detected gait cycles and a reference CoM-height channel to CyclePairs
// (docs/datasets.md "How pairs are built"). Shared by the cohort generator and
// every recorded-data conversion, so all datasets pair cycles the same way.
//
// Inputs : cycles from the kinematics segmenter (both sides, in detection
//          order), a reference series (CoM / pelvis height in metres over
//          time), the subject's description and a speed per cycle.
// Outputs: one CyclePair per consecutive (k, k+1) pair of the chosen side:
//          inputs = cycle k's resampled hip/knee flexion [deg], speed over k,
//          height, leg ratio; target = reference / height at the 100 times
//          t0 + j (t1 - t0) / 100, j = 0..99, over cycle k+1's DETECTED
//          boundaries [t0, t1), interpolated linearly in time.
// A pair is skipped when k and k+1 are not adjacent (index gap or boundaries
// that do not meet: a missed or dropped cycle), when either cycle contains
// invalid samples, when k starts before min_start_s, or when cycle k+1 is not
// covered by the reference.

#include "core/types.hpp"
#include "estimation/dataset.hpp"
#include "kinematics/segmentation.hpp"
#include "subject/walker.hpp"

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace bws::datasets {

// The walker's true segment orientations and angles as the pipeline's sample
// (every joint valid): the `true angles` input of cohorts and tests.
kinematics::AngleSample truth_sample(const subject::WalkerSample& s);

// A sampled signal with strictly increasing times (checked by check_series).
struct Series {
  std::string source;  // for messages
  std::vector<double> t, v;
};
// Throws "<source>: ..." for unequal lengths, fewer than 2 samples, a
// non-finite value or time that does not increase (naming the sample index).
void check_series(const Series& s);
// Linear interpolation; throws if t lies outside [t.front(), t.back()].
double interpolate(const Series& s, double t);
// 100 values at t0 + j (t1 - t0) / 100, each divided by scale.
estimation::Curve resample(const Series& s, double t0, double t1, double scale);

struct PairContext {
  int32_t subject = 0;
  estimation::SubjectProfile profile = estimation::SubjectProfile::Recorded;
  Side side = Side::Right;  // the non-paretic side whose cycles are used
  double height_m = 0;
  double leg_ratio = 0;
  double min_start_s = -std::numeric_limits<double>::infinity();
  // Speed over cycle k from its boundaries; constant for the treadmill.
  std::function<double(double t0, double t1)> speed_mps;
};

std::vector<estimation::CyclePair> pair_cycles(const std::vector<kinematics::GaitCycle>& cycles, const Series& com_m,
                                               const PairContext& ctx, size_t max_pairs = SIZE_MAX);

// The sampling rate of a series of times (increasing): 1 / the median step.
// Throws "source: sampling rate 25.0 Hz is below the 50 Hz the segmentation
// needs". A file at exactly 50 Hz passes: its steps, parsed from text like
// 0.02 and 0.04, differ from 1/50 s by rounding (the check allows 1e-6).
double series_rate_hz(const std::vector<double>& t, const std::string& source);

// Joint-angle time series (e.g. read from a CSV) run through the same online
// segmenter `bws kinematics` uses. Only hip flexion drives the cycle
// boundaries, so the missing segment orientations (identity) do not matter;
// heel-strike/toe-off events are not produced. valid[i] = false marks a
// sample whose angles are unusable (both joints of both sides).
std::vector<kinematics::GaitCycle> segment_angle_series(const std::vector<double>& t,
                                                        const std::vector<LegAngles>& angles,
                                                        const std::vector<bool>& valid, const std::string& source);

}  // namespace bws::datasets
