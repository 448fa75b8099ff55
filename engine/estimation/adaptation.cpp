#include "estimation/adaptation.hpp"

#include "core/error.hpp"
#include "estimation/features.hpp"
#include "estimation/predictor.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace bws::estimation {
namespace {

constexpr size_t S = kCyclePoints;

// The model's prediction for every pair (normalised units).
std::vector<Curve> predictions(const LstmModel& m, const std::vector<CyclePair>& pairs) {
  LstmPredictor p(m);
  std::vector<float> x(S * kInputFeatures);
  std::vector<Curve> out(pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) {
    pair_features(pairs[k], k, x.data());
    p.predict(x.data(), out[k].data());
  }
  return out;
}

double rmse_mm(const std::vector<CyclePair>& pairs, const std::vector<Curve>& pred) {
  double se = 0;
  for (size_t k = 0; k < pairs.size(); ++k)
    for (size_t t = 0; t < S; ++t) {
      const double e = (double(pred[k][t]) - pairs[k].com_next[t]) * pairs[k].height_m * 1e3;
      se += e * e;
    }
  return std::sqrt(se / double(pairs.size() * S));
}

}  // namespace

const char* adapt_mode_name(AdaptMode m) { return m == AdaptMode::Offset ? "offset" : "curve"; }

std::vector<double> mean_residual(const std::vector<CyclePair>& pairs, const std::vector<Curve>& predicted) {
  if (pairs.size() != predicted.size() || pairs.empty())
    throw Error("mean_residual: " + std::to_string(pairs.size()) + " pairs and " + std::to_string(predicted.size()) +
                " predicted curves (need the same number, at least one)");
  std::vector<double> curve(S, 0.0);
  for (size_t k = 0; k < pairs.size(); ++k)
    for (size_t t = 0; t < S; ++t) curve[t] += double(pairs[k].com_next[t]) - predicted[k][t];
  for (double& c : curve) c /= double(pairs.size());
  return curve;
}

Adaptation adapt(const LstmModel& m, const std::vector<CyclePair>& pairs, AdaptMode mode, const std::string& source) {
  if (pairs.empty()) throw Error(source + ": no cycle pairs to adapt on");
  m.validate("adapt");
  if (m.arch.inputs != kInputFeatures || m.arch.outputs != 1 || m.arch.steps != kCyclePoints)
    throw Error("adapt: the model's shape (inputs " + std::to_string(m.arch.inputs) + ", outputs " +
                std::to_string(m.arch.outputs) + ", steps " + std::to_string(m.arch.steps) +
                ") is not that of cycle pairs (4, 1, 100)");
  try {
    for (size_t k = 0; k < pairs.size(); ++k) check_pair(pairs[k], k);
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }

  const std::vector<Curve> before = predictions(m, pairs);
  const std::vector<double> curve = mean_residual(pairs, before);
  double height = 0;
  for (const CyclePair& p : pairs) height += p.height_m;
  height /= double(pairs.size());
  double offset = 0;
  for (double c : curve) offset += c;
  offset /= double(S);

  Adaptation a;
  a.model = m;
  if (mode == AdaptMode::Offset) {
    a.model.out_mean[0] = static_cast<float>(double(m.out_mean[0]) + offset);
  } else {
    LinearSkip& k = a.model.skip;
    if (!k.present()) {  // a skip path that only carries the curve
      k.feature_mean.assign(kSkipFeatures, 0.0f);
      k.feature_sd.assign(kSkipFeatures, 1.0f);
      k.weights.assign(static_cast<size_t>(kSkipFeatures) * S, 0.0f);
      k.intercept.assign(S, 0.0f);
    }
    for (size_t t = 0; t < S; ++t) k.intercept[t] = static_cast<float>(double(k.intercept[t]) + curve[t]);
  }
  a.pairs = pairs.size();
  a.offset_mm = offset * height * 1e3;
  a.rmse_before_mm = rmse_mm(pairs, before);
  a.rmse_after_mm = rmse_mm(pairs, predictions(a.model, pairs));

  std::vector<int32_t> subjects;
  for (const CyclePair& p : pairs) subjects.push_back(p.subject);
  std::sort(subjects.begin(), subjects.end());
  subjects.erase(std::unique(subjects.begin(), subjects.end()), subjects.end());
  nlohmann::json prov = nlohmann::json::parse(m.provenance_json);
  if (!prov.is_object()) prov = {{"original", prov}};
  prov["adaptations"].push_back({{"mode", adapt_mode_name(mode)},
                                 {"source", source},
                                 {"pairs", pairs.size()},
                                 {"subjects", subjects},
                                 {"offset_norm", offset},
                                 {"offset_mm", a.offset_mm},
                                 {"in_sample_rmse_mm", {{"before", a.rmse_before_mm}, {"after", a.rmse_after_mm}}}});
  a.model.provenance_json = prov.dump();
  a.model.validate("adapted model");
  return a;
}

}  // namespace bws::estimation
