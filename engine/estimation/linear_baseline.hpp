#pragma once
// A second baseline beside the per-speed template (docs/estimation-results.md):
// ridge regression from the cycle the LSTM sees to the 100 points of the next
// one. It shows how much of cycle k+1 a linear map of cycle k already explains,
// so an LSTM that does not beat it has learned no more than that.
//
// The same map is the LSTM's optional skip path (model.hpp LinearSkip):
// to_skip() stores it in a model, from_skip() predicts from a stored one, so
// the baseline and the skip path are one piece of code.
//
// Features (kFeatures = 23, each standardised over the training pairs):
// leg ratio, speed, speed squared, and hip and knee flexion at every 10th
// point of the cycle (phases 0, 0.1, ..., 0.9). Targets: com_next (CoM height /
// body height, 100 points), centred; the intercept is the training mean.
// Fitted in double with Eigen (LDLT of the regularised normal equations); the
// same pairs in the same order give the same bits.

#include "estimation/dataset.hpp"
#include "estimation/model.hpp"

#include <Eigen/Core>
#include <vector>

namespace bws::estimation {

class LinearBaseline {
 public:
  static constexpr int kSampledPoints = kSkipSampledPoints;  // hip and knee flexion at points 0, 10, ..., 90
  static constexpr int kFeatures = kSkipFeatures;            // leg ratio, speed, speed^2, then the samples
  static_assert(kCyclePoints % kSampledPoints == 0, "samples fall on points of the cycle");
  static constexpr double kDefaultRidge = kSkipDefaultRidge;

  // ridge: lambda of (X'X + lambda n I) W = X'Y on the standardised features.
  // Throws bws::Error for fewer training pairs than features or a ridge that
  // is negative or not finite.
  static LinearBaseline fit(const std::vector<CyclePair>& training, double ridge = kDefaultRidge);

  // The fitted map rounded to float, as a model stores it; and a baseline
  // that predicts from a stored skip (throws bws::Error for wrong sizes).
  LinearSkip to_skip() const;
  static LinearBaseline from_skip(const LinearSkip& skip);

  // features: cycle k in the network's raw input layout (kCyclePoints x
  // kInputFeatures, row-major, features.hpp); out: kCyclePoints values.
  // Allocation-free (the predictor calls it per cycle).
  void predict(const float* features, float* out) const;
  Curve predict(const CyclePair& p) const;
  std::vector<Curve> predict(const std::vector<CyclePair>& pairs) const;
  size_t training_pairs() const { return n_; }

 private:
  using FeatureVector = Eigen::Matrix<double, kFeatures, 1>;
  static FeatureVector raw_features(const float* features);
  FeatureVector mean_ = FeatureVector::Zero(), sd_ = FeatureVector::Ones();
  Eigen::Matrix<double, kFeatures, kCyclePoints> weights_ = decltype(weights_)::Zero();
  Eigen::Matrix<double, kCyclePoints, 1> intercept_ = decltype(intercept_)::Zero();
  size_t n_ = 0;
};

}  // namespace bws::estimation
