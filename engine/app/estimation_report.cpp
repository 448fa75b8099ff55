#include "app/estimation_report.hpp"

#include "estimation/features.hpp"
#include "estimation/predictor.hpp"

namespace bws::app {

using estimation::Curve;

std::vector<Curve> predict_pairs(const estimation::LstmModel& model, const std::vector<estimation::CyclePair>& pairs,
                                 size_t* speed_clamped) {
  estimation::LstmPredictor predictor(model);
  std::vector<float> features(estimation::kCyclePoints * estimation::kInputFeatures), out;
  std::vector<Curve> curves(pairs.size());
  size_t clamped = 0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    estimation::pair_features(pairs[i], i, features.data());
    clamped += predictor.predict(features, out).speed_clamped ? 1 : 0;
    std::copy(out.begin(), out.end(), curves[i].begin());
  }
  if (speed_clamped) *speed_clamped = clamped;
  return curves;
}

nlohmann::json template_json(const estimation::TemplateBaseline& t) {
  return {{"speeds_mps", t.speeds()}, {"curves", t.curves()}, {"counts", t.counts()}};
}

std::optional<estimation::TemplateBaseline> template_from_provenance(const nlohmann::json& provenance) {
  if (!provenance.is_object() || !provenance.contains("template_baseline")) return std::nullopt;
  const auto& t = provenance["template_baseline"];
  return estimation::TemplateBaseline::from_curves(t.at("speeds_mps").get<std::vector<double>>(),
                                                   t.at("curves").get<std::vector<Curve>>(),
                                                   t.at("counts").get<std::vector<size_t>>());
}

BaselinePredictions template_predictions(const estimation::TemplateBaseline& t,
                                         const std::vector<estimation::CyclePair>& pairs) {
  return {"template", "per-speed template baseline", t.predict(pairs)};
}

BaselinePredictions linear_predictions(const estimation::LinearBaseline& b,
                                       const std::vector<estimation::CyclePair>& pairs) {
  return {"linear", "linear (ridge) baseline", b.predict(pairs)};
}

std::string model_label(const estimation::LstmModel& m) { return m.skip.present() ? "LSTM + linear skip" : "LSTM"; }

AccuracyText accuracy_report(const std::vector<estimation::CyclePair>& pairs, const std::vector<Curve>& lstm,
                             const std::vector<BaselinePredictions>& baselines,
                             const estimation::ErrorOptions& options, const std::string& title,
                             const std::string& label) {
  AccuracyText r;
  const auto lstm_errors = estimation::pair_errors(pairs, lstm, options);
  const auto lstm_summary = estimation::summarise(lstm_errors);
  r.text = estimation::format_report(lstm_summary, title + " — " + label);
  r.json["lstm"] = nlohmann::json::parse(estimation::report_json(lstm_summary));
  for (const BaselinePredictions& b : baselines) {
    const auto errors = estimation::pair_errors(pairs, b.curves, options);
    const auto summary = estimation::summarise(errors);
    r.text += "\n" + estimation::format_report(summary, title + " — " + b.title);
    const auto cmp = estimation::compare_paired(lstm_errors, errors);
    r.text += "\n" + estimation::format_comparison(cmp, label, b.key);
    r.json[b.key] = nlohmann::json::parse(estimation::report_json(summary));
    r.json["lstm_vs_" + b.key] = nlohmann::json::parse(estimation::comparison_json(cmp, label, b.key));
  }
  return r;
}

}  // namespace bws::app
