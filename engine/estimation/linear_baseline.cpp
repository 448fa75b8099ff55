#include "estimation/linear_baseline.hpp"

#include "core/error.hpp"
#include "estimation/features.hpp"

#include <Eigen/Cholesky>
#include <array>
#include <cmath>
#include <string>

namespace bws::estimation {

namespace {
using PairFeatures = std::array<float, static_cast<size_t>(kCyclePoints * kInputFeatures)>;
// pair_index only names the pair in the error for a non-finite value.
PairFeatures features_of(const CyclePair& p, size_t pair_index) {
  PairFeatures x;
  pair_features(p, pair_index, x.data());
  return x;
}
}  // namespace

LinearBaseline::FeatureVector LinearBaseline::raw_features(const float* x) {
  // Feature columns of the input layout (features.hpp): 0 leg ratio, 1 speed, 2 hip, 3 knee.
  constexpr int I = kInputFeatures, step = kCyclePoints / kSampledPoints;
  FeatureVector f;
  f(0) = x[0];
  f(1) = x[1];
  f(2) = static_cast<double>(x[1]) * x[1];
  for (int j = 0; j < kSampledPoints; ++j) {
    f(3 + j) = x[step * j * I + 2];
    f(3 + kSampledPoints + j) = x[step * j * I + 3];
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
    X.row(i) = raw_features(features_of(p, static_cast<size_t>(i)).data()).transpose();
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

LinearSkip LinearBaseline::to_skip() const {
  LinearSkip s;
  for (int f = 0; f < kFeatures; ++f) {
    s.feature_mean.push_back(static_cast<float>(mean_(f)));
    s.feature_sd.push_back(static_cast<float>(sd_(f)));
    for (int t = 0; t < kCyclePoints; ++t) s.weights.push_back(static_cast<float>(weights_(f, t)));
  }
  for (int t = 0; t < kCyclePoints; ++t) s.intercept.push_back(static_cast<float>(intercept_(t)));
  return s;
}

LinearBaseline LinearBaseline::from_skip(const LinearSkip& s) {
  constexpr auto F = static_cast<size_t>(kFeatures), S = static_cast<size_t>(kCyclePoints);
  if (s.feature_mean.size() != F || s.feature_sd.size() != F || s.weights.size() != F * S || s.intercept.size() != S)
    throw Error("linear skip: sizes do not match " + std::to_string(F) + " features x " + std::to_string(S) +
                " points");
  LinearBaseline b;
  for (size_t f = 0; f < F; ++f) {
    b.mean_(static_cast<Eigen::Index>(f)) = s.feature_mean[f];
    b.sd_(static_cast<Eigen::Index>(f)) = s.feature_sd[f];
    for (size_t t = 0; t < S; ++t)
      b.weights_(static_cast<Eigen::Index>(f), static_cast<Eigen::Index>(t)) = s.weights[f * S + t];
  }
  for (size_t t = 0; t < S; ++t) b.intercept_(static_cast<Eigen::Index>(t)) = s.intercept[t];
  return b;
}

void LinearBaseline::predict(const float* features, float* out) const {
  const FeatureVector z = ((raw_features(features) - mean_).array() / sd_.array()).matrix();
  const Eigen::Matrix<double, kCyclePoints, 1> y = intercept_ + weights_.transpose() * z;
  for (int j = 0; j < kCyclePoints; ++j) out[j] = static_cast<float>(y(j));
}

Curve LinearBaseline::predict(const CyclePair& p) const {
  Curve c{};
  predict(features_of(p, 0).data(), c.data());
  return c;
}

std::vector<Curve> LinearBaseline::predict(const std::vector<CyclePair>& pairs) const {
  std::vector<Curve> out;
  out.reserve(pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    Curve c{};
    predict(features_of(pairs[i], i).data(), c.data());
    out.push_back(c);
  }
  return out;
}

}  // namespace bws::estimation
