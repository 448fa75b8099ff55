#include "estimation/model.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"
#include "estimation/dataset.hpp"

#include <cmath>

namespace bws::estimation {

ParamLayout param_layout(const LstmArchitecture& a) {
  ParamLayout p;
  size_t off = 0;
  const size_t g = 4 * static_cast<size_t>(a.units);
  for (int l = 0; l < a.layers; ++l) {
    LayerOffsets lo;
    lo.in = l == 0 ? a.inputs : a.units;
    lo.wx = off;
    off += g * static_cast<size_t>(lo.in);
    lo.wh = off;
    off += g * static_cast<size_t>(a.units);
    lo.b = off;
    off += g;
    p.layer.push_back(lo);
  }
  p.wy = off;
  off += static_cast<size_t>(a.outputs) * static_cast<size_t>(a.units);
  p.by = off;
  off += static_cast<size_t>(a.outputs);
  p.total = off;
  return p;
}

void validate_architecture(const LstmArchitecture& a) {
  auto check = [](int v, int lo, int hi, const char* name) {
    if (v < lo || v > hi)
      throw Error(std::string("LSTM architecture: ") + name + " = " + std::to_string(v) +
                  " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
  };
  check(a.inputs, 1, 64, "inputs");
  check(a.layers, 1, 8, "layers");
  check(a.units, 1, 1024, "units");
  check(a.outputs, 1, 64, "outputs");
  check(a.steps, 1, 10000, "steps");
}

std::string param_block_name(const LstmArchitecture& a, size_t index) {
  const ParamLayout p = param_layout(a);
  const size_t g = 4 * static_cast<size_t>(a.units);
  for (size_t l = 0; l < p.layer.size(); ++l) {
    const auto& lo = p.layer[l];
    const std::string name = "layer " + std::to_string(l);
    if (index >= lo.wx && index < lo.wh) return name + " W_x";
    if (index >= lo.wh && index < lo.b) return name + " W_h";
    if (index >= lo.b && index < lo.b + g) return name + " b";
  }
  return index >= p.by ? "head b_y" : "head W_y";
}

LstmModel LstmModel::zeros(const LstmArchitecture& a) {
  validate_architecture(a);
  LstmModel m;
  m.arch = a;
  m.params.assign(param_layout(a).total, 0.0f);
  m.in_mean.assign(static_cast<size_t>(a.inputs), 0.0f);
  m.in_sd.assign(static_cast<size_t>(a.inputs), 1.0f);
  m.out_mean.assign(static_cast<size_t>(a.outputs), 0.0f);
  m.out_sd.assign(static_cast<size_t>(a.outputs), 1.0f);
  return m;
}

void LstmModel::init_gaussian(Rng& rng, float sd) {
  const ParamLayout p = param_layout(arch);
  params.assign(p.total, 0.0f);
  const size_t H = static_cast<size_t>(arch.units);
  for (const auto& lo : p.layer) {
    for (size_t i = lo.wx; i < lo.b; ++i) params[i] = static_cast<float>(rng.normal(0.0, sd));
    for (size_t i = 0; i < H; ++i) params[lo.b + H + i] = 1.0f;  // forget-gate bias
  }
  for (size_t i = p.wy; i < p.by; ++i) params[i] = static_cast<float>(rng.normal(0.0, sd));
}

void LstmModel::validate(const std::string& context) const {
  validate_architecture(arch);
  const size_t n = param_layout(arch).total;
  if (params.size() != n)
    throw Error(context + ": " + std::to_string(params.size()) + " parameters, architecture needs " +
                std::to_string(n));
  if (in_mean.size() != static_cast<size_t>(arch.inputs) || in_sd.size() != static_cast<size_t>(arch.inputs) ||
      out_mean.size() != static_cast<size_t>(arch.outputs) || out_sd.size() != static_cast<size_t>(arch.outputs))
    throw Error(context + ": normalisation sizes do not match the architecture");
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(params[i]))
      throw Error(context + ": weight " + std::to_string(i) + " (" + param_block_name(arch, i) + ") is " +
                  (std::isnan(params[i]) ? "nan" : "inf"));
  auto finite_sd = [&](const std::vector<float>& mean, const std::vector<float>& sd, const char* what) {
    for (size_t i = 0; i < mean.size(); ++i)
      if (!std::isfinite(mean[i]) || !std::isfinite(sd[i]) || !(sd[i] > 0))
        throw Error(context + ": " + what + " normalisation " + std::to_string(i) + " is invalid (mean " +
                    std::to_string(mean[i]) + ", sd " + std::to_string(sd[i]) + ")");
  };
  finite_sd(in_mean, in_sd, "input");
  finite_sd(out_mean, out_sd, "output");
  if (!skip.present()) return;
  // The skip's features are the cycle-pair layout's (dataset.hpp), one output per point.
  if (arch.inputs != kInputFeatures || arch.outputs != 1 || arch.steps != kCyclePoints)
    throw Error(context + ": a linear skip path needs inputs 4, outputs 1 and steps 100 (got " +
                std::to_string(arch.inputs) + ", " + std::to_string(arch.outputs) + ", " + std::to_string(arch.steps) +
                ")");
  const auto F = static_cast<size_t>(kSkipFeatures), S = static_cast<size_t>(arch.steps);
  if (skip.feature_mean.size() != F || skip.feature_sd.size() != F || skip.weights.size() != F * S ||
      skip.intercept.size() != S)
    throw Error(context + ": linear skip sizes do not match " + std::to_string(F) + " features x " +
                std::to_string(S) + " points");
  finite_sd(skip.feature_mean, skip.feature_sd, "linear skip feature");
  auto finite = [&](const std::vector<float>& v, const char* what) {
    for (size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        throw Error(context + ": linear skip " + what + " " + std::to_string(i) + " is " +
                    (std::isnan(v[i]) ? "nan" : "inf"));
  };
  finite(skip.weights, "weight");
  finite(skip.intercept, "intercept");
}

}  // namespace bws::estimation
