#pragma once
// The per-speed template baseline the LSTM has to beat (issue 3, Measure):
// the mean normalised CoM curve (com_next) of the TRAINING pairs at each
// trained speed. Its prediction for a pair at speed v is that curve,
// linearly interpolated point by point between the two nearest trained
// speeds (the nearest one outside the trained range: no extrapolation).
// Multiplying by the pair's body height (the metrics do) scales it to metres.
// Speeds are grouped at 0.01 m/s (cohort speeds are exact 0.2 steps).
// It ignores the input cycle's angles: it knows only the speed.

#include "estimation/dataset.hpp"
#include "estimation/metrics.hpp"

#include <vector>

namespace bws::estimation {

class TemplateBaseline {
 public:
  // Throws bws::Error for an empty training set.
  static TemplateBaseline fit(const std::vector<CyclePair>& training);
  // Rebuilds a fitted baseline (e.g. stored in a model's provenance). Throws
  // bws::Error unless speeds ascend and the three vectors have equal sizes.
  static TemplateBaseline from_curves(std::vector<double> speeds, std::vector<Curve> curves,
                                      std::vector<size_t> counts);

  Curve predict(float speed_mps) const;
  Curve predict(const CyclePair& p) const { return predict(p.speed_mps); }
  std::vector<Curve> predict(const std::vector<CyclePair>& pairs) const;

  const std::vector<double>& speeds() const { return speeds_; }  // ascending, m/s
  const std::vector<Curve>& curves() const { return curves_; }   // mean com_next per speed
  const std::vector<size_t>& counts() const { return counts_; }  // training pairs per speed

 private:
  std::vector<double> speeds_;
  std::vector<Curve> curves_;
  std::vector<size_t> counts_;
};

}  // namespace bws::estimation
