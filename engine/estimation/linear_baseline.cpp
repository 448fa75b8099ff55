#include "estimation/linear_baseline.hpp"

#include "core/error.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <string>

namespace bws::estimation {

LinearBaseline::FeatureVector LinearBaseline::raw_features(const CyclePair& p) {
  FeatureVector f;
  f(0) = p.leg_ratio;
  f(1) = p.speed_mps;
  f(2) = static_cast<double>(p.speed_mps) * p.speed_mps;
  constexpr int step = kCyclePoints / kSampledPoints;
  for (int j = 0; j < kSampledPoints; ++j) {
    f(3 + j) = p.hip_flexion_deg[static_cast<size_t>(step * j)];
    f(3 + kSampledPoints + j) = p.knee_flexion_deg[static_cast<size_t>(step * j)];
  }
  return f;
}

LinearBaseline LinearBaseline::fit(const std::vector<CyclePair>& training, double ridge) {
  if (!(ridge >= 0) || !std::isfinite(ridge))
    throw Error("linear baseline: ridge " + std::to_string(ridge) + " must be a finite number >= 0");
  if (training.size() <= static_cast<size_t>(kFeatures))
    throw Error("linear baseline: " + std::to_string(training.size()) + " training pairs for " +
                std::to_string(kFeatures) + " features: too few to fit");
  const auto n = static_cast<Eigen::Index>(training.size());
  Eigen::MatrixXd X(n, kFeatures), Y(n, kCyclePoints);
  for (Eigen::Index i = 0; i < n; ++i) {
    const CyclePair& p = training[static_cast<size_t>(i)];
    X.row(i) = raw_features(p).transpose();
    for (int j = 0; j < kCyclePoints; ++j) Y(i, j) = p.com_next[static_cast<size_t>(j)];
  }
  LinearBaseline b;
  b.n_ = training.size();
  b.mean_ = X.colwise().mean().transpose();
  b.intercept_ = Y.colwise().mean().transpose();
  X.rowwise() -= b.mean_.transpose();
  Y.rowwise() -= b.intercept_.transpose();
  for (int k = 0; k < kFeatures; ++k) {
    const double sd = std::sqrt(X.col(k).squaredNorm() / static_cast<double>(n));
    // A feature constant over the training set (one speed only) carries no
    // information: its column stays zero (its weight comes out 0).
    b.sd_(k) = sd > 1e-12 ? sd : 1.0;
    X.col(k) /= b.sd_(k);
  }
  Eigen::MatrixXd A = X.transpose() * X;
  // The 1e-12 floor keeps a zero column solvable when ridge = 0.
  A.diagonal().array() += (ridge + 1e-12) * static_cast<double>(n);
  b.weights_ = A.ldlt().solve(X.transpose() * Y);
  return b;
}

Curve LinearBaseline::predict(const CyclePair& p) const {
  const FeatureVector z = ((raw_features(p) - mean_).array() / sd_.array()).matrix();
  const Eigen::Matrix<double, kCyclePoints, 1> y = intercept_ + weights_.transpose() * z;
  Curve c{};
  for (int j = 0; j < kCyclePoints; ++j) c[static_cast<size_t>(j)] = static_cast<float>(y(j));
  return c;
}

std::vector<Curve> LinearBaseline::predict(const std::vector<CyclePair>& pairs) const {
  std::vector<Curve> out;
  out.reserve(pairs.size());
  for (const CyclePair& p : pairs) out.push_back(predict(p));
  return out;
}

}  // namespace bws::estimation
