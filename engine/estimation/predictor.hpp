#pragma once
// Fast inference: one cycle (steps x inputs raw features, row-major) in, the
// normalised CoM curve of the next cycle out (the model's linear skip path
// added when it has one, fed the same clamped features). fp32, Eigen (AVX2+FMA), all
// buffers allocated at construction, no heap allocation per call,
// deterministic. Not thread-safe: one predictor per thread (EstimatorWorker).
//
// Speed policy (docs/estimation.md): the model stores the speed range it was
// trained on. A feature speed outside it is CLAMPED into the range and the
// call reports it in PredictInfo (the CLI prints a warning); non-finite
// features are refused with a bws::Error naming the point and feature.

#include "estimation/dataset.hpp"
#include "estimation/model.hpp"

#include <memory>
#include <vector>

namespace bws::estimation {

class InferenceKernel;
class LinearBaseline;

struct PredictInfo {
  bool speed_clamped = false;
  float speed_in_mps = 0;    // the speed of point 0 as given
  float speed_used_mps = 0;  // after clamping
};

class LstmPredictor {
 public:
  explicit LstmPredictor(const LstmModel& model);
  ~LstmPredictor();
  LstmPredictor(const LstmPredictor&) = delete;
  LstmPredictor& operator=(const LstmPredictor&) = delete;

  // features: steps*inputs floats; out: steps*outputs floats (CoM / height).
  PredictInfo predict(const float* features, float* out);
  // Length-checked form: throws if features.size() != steps*inputs; out is
  // resized to steps*outputs (no allocation once it has that size).
  PredictInfo predict(const std::vector<float>& features, std::vector<float>& out);

  const LstmArchitecture& architecture() const { return arch_; }
  float speed_min_mps() const { return speed_min_; }
  float speed_max_mps() const { return speed_max_; }
  // Activation/scratch buffers (excludes weights), and the bytes of the
  // weights as the kernel holds them (repacked; network.hpp).
  size_t state_bytes() const;
  size_t weight_bytes() const;

 private:
  LstmArchitecture arch_;
  std::vector<float> in_mean_, in_inv_sd_, out_mean_, out_sd_;
  float speed_min_ = 0, speed_max_ = 0;
  std::vector<float> xbuf_, ybuf_;
  std::unique_ptr<InferenceKernel> kernel_;
  std::unique_ptr<LinearBaseline> skip_;  // null: no skip path
  std::vector<float> clamped_, skipbuf_;  // the raw features after clamping; the skip's output
};

// Plain scalar reference (simple loops, no Eigen, std::tanh/std::exp): the
// benchmark's baseline and the tests' independent check of the fast path.
class ReferencePredictor {
 public:
  explicit ReferencePredictor(const LstmModel& model);
  void predict(const float* features, float* out);

 private:
  LstmModel m_;
  ParamLayout p_;
  std::vector<float> x_, g_, h_, c_, seq_, next_;
};

}  // namespace bws::estimation
