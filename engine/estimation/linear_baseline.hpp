#pragma once
// A second baseline beside the per-speed template (docs/estimation-results.md):
// ridge regression from the cycle the LSTM sees to the 100 points of the next
// one. It shows how much of cycle k+1 a linear map of cycle k already explains,
// so an LSTM that does not beat it has learned no more than that.
//
// Features (kFeatures = 23, each standardised over the training pairs):
// leg ratio, speed, speed squared, and hip and knee flexion at every 10th
// point of the cycle (phases 0, 0.1, ..., 0.9). Targets: com_next (CoM height /
// body height, 100 points), centred; the intercept is the training mean.
// Fitted in double with Eigen (LDLT of the regularised normal equations); the
// same pairs in the same order give the same bits.

#include "estimation/dataset.hpp"

#include <Eigen/Core>
#include <vector>

namespace bws::estimation {

class LinearBaseline {
 public:
  static constexpr int kSampledPoints = 10;                 // hip and knee flexion at points 0, 10, ..., 90
  static constexpr int kFeatures = 3 + 2 * kSampledPoints;  // leg ratio, speed, speed^2, then the samples
  static constexpr double kDefaultRidge = 1e-3;

  // ridge: lambda of (X'X + lambda n I) W = X'Y on the standardised features.
  // Throws bws::Error for fewer training pairs than features or a ridge that
  // is negative or not finite.
  static LinearBaseline fit(const std::vector<CyclePair>& training, double ridge = kDefaultRidge);

  Curve predict(const CyclePair& p) const;
  std::vector<Curve> predict(const std::vector<CyclePair>& pairs) const;
  size_t training_pairs() const { return n_; }

 private:
  using FeatureVector = Eigen::Matrix<double, kFeatures, 1>;
  static FeatureVector raw_features(const CyclePair& p);
  FeatureVector mean_ = FeatureVector::Zero(), sd_ = FeatureVector::Ones();
  Eigen::Matrix<double, kFeatures, kCyclePoints> weights_ = decltype(weights_)::Zero();
  Eigen::Matrix<double, kCyclePoints, 1> intercept_ = decltype(intercept_)::Zero();
  size_t n_ = 0;
};

}  // namespace bws::estimation
