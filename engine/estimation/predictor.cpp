#include "estimation/predictor.hpp"

#include "core/error.hpp"
#include "estimation/cpu_check.hpp"
#include "estimation/features.hpp"
#include "estimation/linear_baseline.hpp"
#include "estimation/network.hpp"

#include <algorithm>

namespace bws::estimation {

LstmPredictor::LstmPredictor(const LstmModel& model) {
  require_cpu_features();
  model.validate("LstmPredictor");
  arch_ = model.arch;
  in_mean_ = model.in_mean;
  in_inv_sd_.resize(in_mean_.size());
  for (size_t i = 0; i < in_mean_.size(); ++i) in_inv_sd_[i] = 1.0f / model.in_sd[i];
  out_mean_ = model.out_mean;
  out_sd_ = model.out_sd;
  speed_min_ = model.speed_min_mps;
  speed_max_ = model.speed_max_mps;
  xbuf_.resize(static_cast<size_t>(arch_.steps * arch_.inputs));
  ybuf_.resize(static_cast<size_t>(arch_.steps * arch_.outputs));
  kernel_ = std::make_unique<InferenceKernel>(arch_, model.params.data());
  if (model.skip.present()) {
    skip_ = std::make_unique<LinearBaseline>(LinearBaseline::from_skip(model.skip));
    clamped_.resize(xbuf_.size());
    skipbuf_.resize(static_cast<size_t>(arch_.steps));
  }
}

LstmPredictor::~LstmPredictor() = default;

PredictInfo LstmPredictor::predict(const float* features, float* out) {
  const int S = arch_.steps, I = arch_.inputs, O = arch_.outputs;
  check_features(features, S, I, "LstmPredictor features");
  PredictInfo info;
  // Speed is feature 1 in the kInputFeatures layout; a model without a
  // recorded range (min >= max) is not clamped.
  const bool has_speed = I == kInputFeatures && speed_max_ > speed_min_;
  if (I == kInputFeatures) info.speed_in_mps = info.speed_used_mps = features[1];
  for (int i = 0; i < S; ++i)
    for (int f = 0; f < I; ++f) {
      float v = features[i * I + f];
      if (has_speed && f == 1) {
        const float c = std::clamp(v, speed_min_, speed_max_);
        if (c != v) {
          info.speed_clamped = true;
          if (i == 0) info.speed_used_mps = c;
        }
        v = c;
      }
      if (skip_) clamped_[static_cast<size_t>(i * I + f)] = v;
      xbuf_[static_cast<size_t>(i * I + f)] = (v - in_mean_[static_cast<size_t>(f)]) * in_inv_sd_[static_cast<size_t>(f)];
    }
  kernel_->run(xbuf_.data(), ybuf_.data());
  // A skip path implies one output per point (LstmModel::validate).
  if (skip_) skip_->predict(clamped_.data(), skipbuf_.data());
  for (int i = 0; i < S; ++i)
    for (int o = 0; o < O; ++o) {
      const auto k = static_cast<size_t>(i * O + o);
      const float base = skip_ ? skipbuf_[static_cast<size_t>(i)] : 0.0f;
      out[k] = base + out_mean_[static_cast<size_t>(o)] + out_sd_[static_cast<size_t>(o)] * ybuf_[k];
    }
  return info;
}

PredictInfo LstmPredictor::predict(const std::vector<float>& features, std::vector<float>& out) {
  const size_t need = static_cast<size_t>(arch_.steps * arch_.inputs);
  if (features.size() != need)
    throw Error("LstmPredictor: feature sequence has " + std::to_string(features.size()) + " values, expected " +
                std::to_string(need) + " (" + std::to_string(arch_.steps) + " points x " +
                std::to_string(arch_.inputs) + " features)");
  out.resize(static_cast<size_t>(arch_.steps * arch_.outputs));
  return predict(features.data(), out.data());
}

size_t LstmPredictor::state_bytes() const {
  return kernel_->state_bytes() + (xbuf_.size() + ybuf_.size() + clamped_.size() + skipbuf_.size()) * sizeof(float);
}

size_t LstmPredictor::weight_bytes() const {
  return kernel_->weight_bytes() + (skip_ ? sizeof(LinearBaseline) : 0);
}

}  // namespace bws::estimation
