#pragma once
// The CoM-height LSTM as data: architecture, one flat fp32 parameter vector,
// input/output normalisation, the trained speed range and provenance.
//
// Inputs : 4 features per point (leg ratio, speed m/s, hip flexion deg, knee
//          flexion deg) of cycle k, `steps` points (100).
// Output : CoM height / body height at each point of cycle k+1.
//
// Flat parameter order (docs/estimation.md, "Model"): for each layer l
// (input size n_l = inputs for l = 0, units otherwise, H = units):
//   W_x[l]  4H x n_l, row-major, gate rows stacked i, f, g, o
//   W_h[l]  4H x H,   row-major, same gate order
//   b[l]    4H        (one bias per gate; PyTorch's b_ih + b_hh summed)
// then the head W_y (outputs x H, row-major) and b_y (outputs).
// Normalisation: x_n = (x - in_mean) / in_sd per feature; the network predicts
// y_n and y = out_mean + out_sd * y_n.
// Optional linear skip path (LinearSkip below, docs/estimation.md "Linear skip
// path"): y = skip(cycle k) + out_mean + out_sd * y_n, so the LSTM learns only
// what a linear map of cycle k leaves unexplained and starts from that map.

#include <cstddef>
#include <string>
#include <vector>

namespace bws {
class Rng;
}

namespace bws::estimation {

struct LstmArchitecture {
  int inputs = 4;
  int layers = 2;
  int units = 120;
  int outputs = 1;
  int steps = 100;  // points per cycle
  bool operator==(const LstmArchitecture& o) const {
    return inputs == o.inputs && layers == o.layers && units == o.units && outputs == o.outputs &&
           steps == o.steps;
  }
};

// Offsets (in floats) of each block inside the flat parameter vector.
struct LayerOffsets {
  size_t wx = 0, wh = 0, b = 0;
  int in = 0;  // input size of the layer
};
struct ParamLayout {
  std::vector<LayerOffsets> layer;
  size_t wy = 0, by = 0, total = 0;
};
ParamLayout param_layout(const LstmArchitecture& a);
// Throws bws::Error naming the bad field if the architecture is unusable.
void validate_architecture(const LstmArchitecture& a);
// "layer 1 W_h" etc. for the block holding parameter `index`; for error messages.
std::string param_block_name(const LstmArchitecture& a, size_t index);

// The skip path's features, from the raw inputs of cycle k (steps x 4):
// leg ratio and speed (point 0), speed squared, then hip flexion and knee
// flexion at every tenth point (0, 10, ..., 90 of 100). Fitted by ridge
// regression (estimation/linear_baseline.hpp) on the training pairs.
inline constexpr int kSkipSampledPoints = 10;
inline constexpr int kSkipFeatures = 3 + 2 * kSkipSampledPoints;
inline constexpr double kSkipDefaultRidge = 1e-3;  // lambda of the ridge fit (linear_baseline.hpp)

// y_skip[t] = intercept[t] + sum_f weights[f * steps + t] * (raw_f - feature_mean[f]) / feature_sd[f]
struct LinearSkip {
  std::vector<float> feature_mean, feature_sd;  // kSkipFeatures each
  std::vector<float> weights;                   // kSkipFeatures x steps, row-major (one row per feature)
  std::vector<float> intercept;                 // steps
  bool present() const { return !weights.empty(); }
};

struct LstmModel {
  LstmArchitecture arch;
  std::vector<float> params;            // param_layout(arch).total floats
  std::vector<float> in_mean, in_sd;    // arch.inputs each
  std::vector<float> out_mean, out_sd;  // arch.outputs each
  float speed_min_mps = 0, speed_max_mps = 0;  // speeds seen in training (input 1)
  LinearSkip skip;                      // empty: the LSTM alone (the paper's network)
  std::string provenance_json = "{}";   // dataset hash, seed, hyperparameters, metrics, version

  // A model of this architecture with zero parameters and identity normalisation.
  static LstmModel zeros(const LstmArchitecture& a);
  // Gaussian initialisation N(0, sd) of every weight, biases zero except the
  // forget gate's, set to 1 (the usual choice that keeps early gradients alive).
  void init_gaussian(Rng& rng, float sd);
  // Throws bws::Error if sizes disagree with arch or a value is not finite.
  void validate(const std::string& context) const;
};

}  // namespace bws::estimation
