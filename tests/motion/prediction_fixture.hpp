#pragma once
// Test helper: a plausible CoM-height prediction, the double-bump vertical
// CoM motion of walking (two oscillations per gait cycle) with uniform steps.
#include "bws/com_prediction_t.hpp"

#include <cmath>

namespace bws::motion::test {

inline com_prediction_t make_prediction(int cycle, double duration_s, double body_height_m = 1.75,
                                        double mean_norm = 0.55, double amp_norm = 0.012, double phase = 0.0) {
  com_prediction_t p{};
  p.utime = 0;
  p.side = 0;
  p.cycle_index = cycle;
  p.model_id = "test";
  p.body_height_m = body_height_m;
  p.duration_s = duration_s;
  const double pi = 3.14159265358979323846;
  for (int i = 0; i < 100; ++i) p.height_norm[i] = mean_norm + amp_norm * std::cos(2.0 * pi * 2.0 * i / 100.0 + phase);
  for (int i = 0; i < 99; ++i) p.dt_s[i] = duration_s / 100.0;
  return p;
}

}  // namespace bws::motion::test
