#pragma once
// The walker's pelvis path for a planned move while the patient walks, from
// what the engine knows: never from the simulator's truth (BWS_TRUTH), so the
// same code runs on a real rig and in replay.
//
// Inputs (session thread, between control ticks):
//   - the lift's own tracking at the sample rate: measured attachment height z
//     and load-cell force F give the pelvis through the harness model,
//     pelvis = z - rest_length - F / k (k: the controller's harness stiffness);
//   - the newest accepted CoM prediction (the cycle VCHA tracks) and its start;
//   - the end times of the predicted leg's gait cycles (the gait period).
// Output: predict(t0, t1) -> a PelvisPath over [t0, t1], its source, its mean
//   and an uncertainty (how far the path may be off, from the engine's own
//   data), which the session adds to the harness zone's margin.
//
// Choice of source (docs/planning.md, "Planned moves in the session"):
//   1. the prediction, when one covers the last cycle: it is what VCHA
//      follows, it looks one cycle ahead, and it is repeated periodically over
//      the horizon (the way LiftTrajectory extrapolates). Uncertainty: the
//      largest |tracking estimate - predicted path| over the last second;
//   2. otherwise (constant BWS without a model) the tracking estimate of the
//      last gait period, repeated. Uncertainty: the largest difference between
//      the last period and the one before;
//   3. with neither (standing, no cycles yet) a constant at the highest
//      estimate of the last second: the slack zone can only be too cautious.

#include "bws/com_prediction_t.hpp"
#include "motion/planning/pelvis_path.hpp"

#include <array>
#include <cstddef>

namespace bws::planning {

enum class PelvisSource { Prediction, Tracking, Standing };
const char* pelvis_source_name(PelvisSource s);  // "prediction", "tracking", "standing"

struct PelvisForecast {
  PelvisPath path;
  PelvisSource source = PelvisSource::Standing;
  double mean_m = 0.0;         // mean of the path over one period (or the constant)
  double uncertainty_m = 0.0;  // see above; capped at kMaxUncertaintyM
};

class PelvisEstimate {
 public:
  static constexpr double kSampleS = 0.01;           // path resolution of the tracking source
  static constexpr std::size_t kCapacity = 400;      // 4 s of tracking at 100 Hz
  static constexpr double kMaxUncertaintyM = 0.03;   // beyond this the estimate is not trusted more

  // Throws bws::Error for a non-positive stiffness or rest length.
  PelvisEstimate(double rest_length_m, double harness_stiffness_npm);

  // Call at about 100 Hz with increasing t; allocation-free (fixed ring).
  // Non-finite values are skipped (a load cell in fault must not poison the path).
  void add_tracking(double t_s, double lift_z_m, double force_n);
  void add_cycle_end(double t_s);
  void set_prediction(const com_prediction_t& prediction, double cycle_start_s);

  // A path covering at least [t0, t1] (t1 > t0). standing_m is the source-3
  // fallback when there is not even a second of tracking.
  PelvisForecast predict(double t0_s, double t1_s, double standing_m) const;

  bool has_prediction() const { return have_prediction_; }

 private:
  struct Sample {
    double t_s;
    double pelvis_m;
  };
  const Sample& at(std::size_t i) const { return ring_[(head_ + kCapacity - count_ + i) % kCapacity]; }
  double tracking_at(double t_s) const;                 // linear in the ring, clamped to its ends
  double predicted_at(double t_s) const;                // periodic continuation of the prediction
  bool prediction_current(double t0_s) const;
  double gait_period_s() const;                         // 0 when unknown

  double rest_length_m_, stiffness_npm_;
  std::array<Sample, kCapacity> ring_{};
  std::size_t head_ = 0, count_ = 0;
  std::array<double, 2> cycle_ends_{{0.0, 0.0}};
  int n_cycle_ends_ = 0;
  com_prediction_t prediction_{};
  double prediction_start_s_ = 0.0;
  std::array<double, 101> knot_t_{};  // knot times of the prediction relative to its start (closing knot last)
  bool have_prediction_ = false;
};

}  // namespace bws::planning
