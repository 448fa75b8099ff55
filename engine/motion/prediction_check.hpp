#pragma once
// Plausibility check of a CoM-height prediction before it becomes a lift
// trajectory. A refused prediction throws bws::Error naming the field and the
// index ("com prediction (cycle 12): height_norm[37] = nan is not finite");
// the supervisor treats that as "prediction implausible" (DESIGN.md §6).
//
// Runs where the prediction is handed over, once per gait cycle; it formats a
// message only when it refuses.

#include "bws/com_prediction_t.hpp"

#include <cstddef>

namespace bws::motion {

inline constexpr std::size_t kPredictionPoints = 100;      // com_prediction_t::height_norm
inline constexpr std::size_t kPredictionSteps = kPredictionPoints - 1;  // com_prediction_t::dt_s

// The band a prediction must lie in. CoM height of walking adults is about
// 0.55 of body height (0.50..0.60 over a cycle, lower with deep knee flexion);
// the band leaves room for hemiplegic gait but refuses numbers no walker makes.
struct PredictionBand {
  double height_norm_min = 0.35;   // [1] of body height
  double height_norm_max = 0.75;   // [1]
  double body_height_min_m = 1.0;  // [m]
  double body_height_max_m = 2.5;  // [m]
  double duration_min_s = 0.4;     // a gait cycle [s]
  double duration_max_s = 5.0;     // slow post-stroke gait [s]
  // sum(dt_s) must be 0.99 duration_s within this fraction of duration_s:
  // the closing step (duration_s - sum) then lies within 0.5..1.5 of the
  // nominal step duration_s / 100, which keeps the periodic spline's wrap
  // interval well-conditioned.
  double dt_sum_tolerance = 0.005;
};

// The same check on raw arrays (replayed or hand-made predictions), which can
// also have the wrong number of points or steps.
void check_prediction(const double* height_norm, std::size_t n_heights, const double* dt_s, std::size_t n_steps,
                      double duration_s, double body_height_m, int cycle_index, const PredictionBand& band);
void check_prediction(const com_prediction_t& prediction, const PredictionBand& band);

}  // namespace bws::motion
