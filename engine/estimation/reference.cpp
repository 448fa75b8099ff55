// The scalar reference LSTM: the same equations as network.cpp written as
// plain loops in the most obvious way, so that the fast path has an
// independent check and the benchmark a baseline.
#include "estimation/predictor.hpp"

#include "estimation/dataset.hpp"

#include <cmath>

namespace bws::estimation {

ReferencePredictor::ReferencePredictor(const LstmModel& model) : m_(model), p_(param_layout(model.arch)) {
  model.validate("ReferencePredictor");
  const auto S = static_cast<size_t>(model.arch.steps), H = static_cast<size_t>(model.arch.units);
  x_.resize(S * static_cast<size_t>(model.arch.inputs));
  g_.resize(4 * H);
  h_.resize(H);
  c_.resize(H);
  seq_.resize(S * H);
  next_.resize(S * H);
}

void ReferencePredictor::predict(const float* features, float* out) {
  const auto& a = m_.arch;
  const size_t S = static_cast<size_t>(a.steps), H = static_cast<size_t>(a.units);
  const size_t I = static_cast<size_t>(a.inputs), O = static_cast<size_t>(a.outputs);
  const float* w = m_.params.data();
  auto raw = [&](size_t t, size_t f) {
    float v = features[t * I + f];
    if (I == kInputFeatures && f == 1 && m_.speed_max_mps > m_.speed_min_mps)
      v = std::fmin(std::fmax(v, m_.speed_min_mps), m_.speed_max_mps);
    return v;
  };
  for (size_t t = 0; t < S; ++t)
    for (size_t f = 0; f < I; ++f) x_[t * I + f] = (raw(t, f) - m_.in_mean[f]) / m_.in_sd[f];
  const float* in = x_.data();
  size_t n_in = I;
  for (const auto& lo : p_.layer) {
    for (size_t j = 0; j < H; ++j) h_[j] = c_[j] = 0;
    for (size_t t = 0; t < S; ++t) {
      for (size_t r = 0; r < 4 * H; ++r) {
        float s = w[lo.b + r];
        for (size_t k = 0; k < n_in; ++k) s += w[lo.wx + r * n_in + k] * in[t * n_in + k];
        for (size_t k = 0; k < H; ++k) s += w[lo.wh + r * H + k] * h_[k];
        g_[r] = s;
      }
      for (size_t j = 0; j < H; ++j) {
        const float i = 1 / (1 + std::exp(-g_[j])), f = 1 / (1 + std::exp(-g_[H + j]));
        const float g = std::tanh(g_[2 * H + j]), o = 1 / (1 + std::exp(-g_[3 * H + j]));
        c_[j] = f * c_[j] + i * g;
        h_[j] = o * std::tanh(c_[j]);
        next_[t * H + j] = h_[j];
      }
    }
    seq_.swap(next_);
    in = seq_.data();
    n_in = H;
  }
  for (size_t t = 0; t < S; ++t)
    for (size_t o = 0; o < O; ++o) {
      float s = w[p_.by + o];
      for (size_t k = 0; k < H; ++k) s += w[p_.wy + o * H + k] * seq_[t * H + k];
      out[t * O + o] = m_.out_mean[o] + m_.out_sd[o] * s;
    }
  if (!m_.skip.present()) return;
  // The linear skip path (model.hpp), written out here independently of
  // linear_baseline.cpp: features of cycle k, standardised, times the weights.
  const LinearSkip& k = m_.skip;
  const size_t step = S / kSkipSampledPoints;
  double feat[kSkipFeatures];
  feat[0] = raw(0, 0);
  feat[1] = raw(0, 1);
  feat[2] = feat[1] * feat[1];
  for (size_t j = 0; j < kSkipSampledPoints; ++j) {
    feat[3 + j] = raw(step * j, 2);
    feat[3 + kSkipSampledPoints + j] = raw(step * j, 3);
  }
  for (size_t t = 0; t < S; ++t) {
    double y = k.intercept[t];
    for (size_t f = 0; f < kSkipFeatures; ++f) y += double(k.weights[f * S + t]) * (feat[f] - k.feature_mean[f]) / k.feature_sd[f];
    out[t * O] += static_cast<float>(y);
  }
}

}  // namespace bws::estimation
