#pragma once
// The walker's predicted pelvis height over time, as the planner's harness
// zones see it: a sampled curve (t, height), linearly interpolated between
// samples and held flat beyond its ends. Inputs: samples from the CoM
// prediction (or a standing patient's measured height). Output: height_at(t)
// and the curve's sharpest slope change, which sizes the margin the planner
// keeps between its discrete validity checks.

#include <vector>

namespace bws::planning {

struct PelvisSample {
  double t_s = 0.0;       // session time [s]
  double height_m = 0.0;  // pelvis (mid-hip) height above the belt [m]
};

class PelvisPath {
 public:
  PelvisPath() = default;  // empty: no patient attached, no harness zones
  // Throws bws::Error naming the sample index for a non-finite value or a
  // time that does not increase.
  explicit PelvisPath(std::vector<PelvisSample> samples);
  // A patient standing still at one height (parked start, rest at the end).
  static PelvisPath constant(double t0_s, double t1_s, double height_m);

  bool empty() const { return samples_.empty(); }
  double start_s() const;
  double end_s() const;
  double height_at(double t_s) const;  // linear interpolation, flat beyond the ends
  double min_height(double t0_s, double t1_s) const;  // over [t0, t1], samples and ends
  double max_height(double t0_s, double t1_s) const;
  // Largest |slope change| at one sample [m/s], and the shortest sample spacing [s].
  double max_slope_change_mps() const { return max_slope_change_; }
  double min_spacing_s() const { return min_spacing_; }
  const std::vector<PelvisSample>& samples() const { return samples_; }

 private:
  std::vector<PelvisSample> samples_;
  double max_slope_change_ = 0.0;
  double min_spacing_ = 0.0;
};

}  // namespace bws::planning
