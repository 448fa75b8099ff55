#pragma once
// Cohorts of virtual subjects for the CoM-height LSTM (docs/datasets.md).
//
// Inputs : CohortOptions (how many healthy / Lovett III / Lovett IV subjects,
//          speeds, cycles per speed, anthropometric distributions,
//          variability, IMU error model, angle source, seed, threads).
// Outputs: a Dataset: for each subject (ascending id) and speed (given order),
//          the first cycles_per_speed CyclePairs of the non-paretic side
//          (healthy: a side drawn per subject), built by pair_cycles() from
//          the kinematics pipeline's detected cycles and the walker's true
//          CoM height; header JSON with the settings and every subject.
// Every random draw comes from bws::Rng forked from the seed by subject id
// and speed index, and units are merged in a fixed order, so the same options
// give the same bytes whatever the thread count or scheduling.

#include "estimation/dataset.hpp"
#include "subject/imu_sim.hpp"
#include "subject/walker.hpp"

#include <cstdint>
#include <functional>
#include <vector>

namespace bws::datasets {

// Normal draws are clipped to [lo, hi] by redrawing (at most 100 times, then clamped).
struct NormalDist {
  double mean = 0, sd = 0, lo = 0, hi = 0;
};

struct CohortOptions {
  int healthy = 11;  // the paper's 11 training subjects
  int lovett_iii = 0;
  int lovett_iv = 0;
  int32_t first_subject_id = 0;  // ids first_subject_id, +1, ...: healthy, then III, then IV
  std::vector<double> speeds = {0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8};
  int cycles_per_speed = 75;  // pairs per subject and speed (paper: 11 x 8 x 75 = 6600)

  // Anthropometrics (sources in docs/datasets.md). Sex is drawn 50/50 and only
  // selects the stature distribution.
  NormalDist height_male_m{1.754, 0.076, 1.55, 2.00};
  NormalDist height_female_m{1.617, 0.071, 1.45, 1.85};
  NormalDist leg_ratio{0.530, 0.015, 0.49, 0.57};
  NormalDist bmi{27.0, 4.5, 18.5, 40.0};  // mass = BMI x height^2

  double variability = 1.0;           // walker's cycle-to-cycle variability scale
  double standing_flexion_sd_deg = 0; // per-subject hip/knee flexion offset during calibration (0 = neutral)
  double stand_s = 3.0;               // standing (calibration) window before each walk
  double skip_walking_s = 3.0;        // cycles starting earlier in the walk are not used (start-up ramp)
  subject::ImuErrorModel imu = subject::ImuErrorModel::measurement_default();
  bool true_angles = false;  // inputs from the walker's true angles instead of the IMU pipeline
  uint64_t seed = 1;
  int threads = 2;

  void validate() const;                               // throws bws::Error naming the bad field
};

struct CohortSubject {
  int32_t id = 0;
  estimation::SubjectProfile profile = estimation::SubjectProfile::Healthy;
  bool male = false;
  subject::Anthropometrics body;
  Side paretic_side = Side::Right;  // healthy: unused
  Side source_side = Side::Left;    // side the pairs come from (non-paretic)
  double standing_hip_flexion_deg = 0, standing_knee_flexion_deg = 0;
};

// The subjects the options describe (draws only; no walking).
std::vector<CohortSubject> draw_subjects(const CohortOptions& opt);

// One subject at one speed: the walk, the pipeline and the pairs. speed_index
// selects the random stream. Exposed for tests.
std::vector<estimation::CyclePair> make_unit(const CohortOptions& opt, const CohortSubject& s, size_t speed_index);

// progress(done, total) is called after each (subject, speed) unit, from a
// worker thread but never concurrently.
using CohortProgress = std::function<void(int done, int total)>;
estimation::Dataset make_cohort(const CohortOptions& opt, const CohortProgress& progress = {});

}  // namespace bws::datasets
