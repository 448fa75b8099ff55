#include "motion/prediction_check.hpp"

#include "core/error.hpp"

#include <cmath>
#include <sstream>
#include <string>

namespace bws::motion {

namespace {

[[noreturn]] void refuse(int cycle_index, const std::string& what) {
  std::ostringstream o;
  o << "com prediction (cycle " << cycle_index << "): " << what;
  throw Error(o.str());
}

std::string field(const char* name, std::size_t i, double value) {
  std::ostringstream o;
  o << name << "[" << i << "] = " << value;
  return o.str();
}

std::string scalar(const char* name, double value) {
  std::ostringstream o;
  o << name << " = " << value;
  return o.str();
}

}  // namespace

void check_prediction(const double* height_norm, std::size_t n_heights, const double* dt_s, std::size_t n_steps,
                      double duration_s, double body_height_m, int cycle_index, const PredictionBand& band) {
  if (n_heights != kPredictionPoints)
    refuse(cycle_index, "height_norm has " + std::to_string(n_heights) + " points, expected " +
                            std::to_string(kPredictionPoints));
  if (n_steps != kPredictionSteps)
    refuse(cycle_index, "dt_s has " + std::to_string(n_steps) + " steps, expected " + std::to_string(kPredictionSteps));
  if (!std::isfinite(body_height_m)) refuse(cycle_index, scalar("body_height_m", body_height_m) + " is not finite");
  if (body_height_m < band.body_height_min_m || body_height_m > band.body_height_max_m) {
    std::ostringstream o;
    o << scalar("body_height_m", body_height_m) << " is outside [" << band.body_height_min_m << ", "
      << band.body_height_max_m << "] m";
    refuse(cycle_index, o.str());
  }
  if (!std::isfinite(duration_s)) refuse(cycle_index, scalar("duration_s", duration_s) + " is not finite");
  if (duration_s < band.duration_min_s || duration_s > band.duration_max_s) {
    std::ostringstream o;
    o << scalar("duration_s", duration_s) << " is outside [" << band.duration_min_s << ", " << band.duration_max_s
      << "] s";
    refuse(cycle_index, o.str());
  }
  for (std::size_t i = 0; i < n_heights; ++i) {
    const double h = height_norm[i];
    if (!std::isfinite(h)) refuse(cycle_index, field("height_norm", i, h) + " is not finite");
    if (h < band.height_norm_min || h > band.height_norm_max) {
      std::ostringstream o;
      o << field("height_norm", i, h) << " is outside the plausible band [" << band.height_norm_min << ", "
        << band.height_norm_max << "] of body height";
      refuse(cycle_index, o.str());
    }
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < n_steps; ++i) {
    const double d = dt_s[i];
    if (!std::isfinite(d)) refuse(cycle_index, field("dt_s", i, d) + " is not finite");
    if (!(d > 0.0)) refuse(cycle_index, field("dt_s", i, d) + " is not positive");
    sum += d;
  }
  const double expected = 0.99 * duration_s;
  if (std::fabs(sum - expected) > band.dt_sum_tolerance * duration_s) {
    std::ostringstream o;
    o << "dt_s sum = " << sum << " s does not match 0.99 * duration_s = " << expected << " s";
    refuse(cycle_index, o.str());
  }
}

void check_prediction(const com_prediction_t& prediction, const PredictionBand& band) {
  check_prediction(prediction.height_norm, kPredictionPoints, prediction.dt_s, kPredictionSteps, prediction.duration_s,
                   prediction.body_height_m, prediction.cycle_index, band);
}

}  // namespace bws::motion
