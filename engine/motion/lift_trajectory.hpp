#pragma once
// The lift set-point trajectory of VCHA (paper §II-B), built from the CoM
// height predictions, one gait cycle at a time.
//
// Input:  com_prediction_t for the upcoming cycle, and the time that cycle
//         starts (the end time of the current cycle, given by the caller).
// Output: (z, ż, z̈) at any time, at the control rate, without allocation.
//
// Positions: z_i = height_norm[i] * body height + harness rest length
//            + pretension / k_harness + height offset, smoothed to a few
//            harmonics of the cycle (smoothing_harmonics),
// at times start + sum(dt_s[0..i-1]); the cycle closes one step after point 99
// (at start + duration_s) and repeats, as a periodic C2 cubic spline.
// A new cycle is blended in from the previous trajectory's (periodic)
// continuation with a quintic smoothstep over the first blend_fraction of the
// new cycle, so position, velocity and acceleration stay continuous. A blend
// never starts before the last sampled time (a late prediction cannot rewrite
// the past) nor before the running blend ends. Without a new prediction the
// last cycle repeats and samples report `extrapolating`. A height-offset change
// is blended the same way, over offset_blend_s.

#include "core/device_config.hpp"
#include "motion/periodic_spline.hpp"
#include "motion/prediction_check.hpp"

#include <array>
#include <cstdint>

namespace bws::motion {

struct TrajectoryConfig {
  double rest_length_m = 0.45;             // DeviceConfig::harness.rest_length_m
  double pretension_n = 40.0;              // DeviceConfig::harness.pretension_n
  double harness_stiffness_npm = 10000.0;  // identified or configured k [N/m]
  double height_offset_m = 0.0;            // script / console offset [m]
  double blend_fraction = 0.3;             // blend window / new cycle duration [1], in (0, 1]
  double offset_blend_s = 1.0;             // blend window of an offset change [s]
  // Each predicted cycle is smoothed to this many harmonics before the spline
  // (motion/harmonic_smoothing.hpp); 0 keeps the predicted points as they are.
  int smoothing_harmonics = 8;
  PredictionBand band;
};

// rest length and pretension from the device, k from the controller gains.
TrajectoryConfig trajectory_config(const DeviceConfig& device, double harness_stiffness_npm);
// Throws bws::Error naming the field.
void validate(const TrajectoryConfig& config);

struct TrajectorySample {
  double z = 0.0;               // [m]
  double v = 0.0;               // [m/s]
  double a = 0.0;               // [m/s^2]
  bool valid = false;           // false until the first prediction
  bool blending = false;        // inside a blend window
  bool extrapolating = false;   // past the end of the newest predicted cycle
  double extrapolated_s = 0.0;  // how far past it [s]; 0 while inside
  int32_t cycle_index = -1;     // newest cycle the sample is based on
};

class LiftTrajectory {
 public:
  explicit LiftTrajectory(const TrajectoryConfig& config);

  // Accepts the prediction for the cycle that starts at start_s. Throws
  // bws::Error naming the field and index if the prediction is implausible;
  // the trajectory is then unchanged.
  void push(const com_prediction_t& prediction, double start_s);
  // Bumpless: blended in from the last sampled time over offset_blend_s.
  void set_height_offset(double offset_m);
  double height_offset() const { return offset_m_; }

  TrajectorySample sample(double t_s);  // advances blends; call with non-decreasing t
  bool has_trajectory() const { return current_ >= 0; }
  double newest_cycle_end_s() const { return slots_[newest_slot()].end_s; }
  void reset();

  // The set-point of point i of the newest cycle (for reports and tests).
  double newest_knot_time(std::size_t i) const { return slots_[newest_slot()].spline.knot(i); }
  double newest_knot_position(std::size_t i) const { return slots_[newest_slot()].spline.value(i); }

 private:
  struct Slot {
    PeriodicCubicSpline spline;
    double end_s = 0.0;
    int32_t cycle_index = -1;
  };
  struct Blend {
    bool active = false;
    int from = -1, to = -1;
    double t0 = 0.0, duration = 1.0;
  };
  struct Pending {
    bool valid = false;
    int slot = -1;
    double t0 = 0.0, duration = 1.0;
  };
  int free_slot() const;
  int newest_slot() const;
  void queue(int slot, double earliest_start, double duration);
  void advance(double t_s);

  TrajectoryConfig config_;
  std::array<Slot, 3> slots_{};
  int current_ = -1;
  Blend blend_;
  Pending pending_;
  double last_t_ = -1e300;
  double offset_m_ = 0.0;
};

}  // namespace bws::motion
