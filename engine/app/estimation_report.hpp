#pragma once
// Shared by `bws train` and `bws eval`: predictions of a model over dataset
// pairs, the template baseline stored in a model's provenance, and the
// accuracy report that compares the model with its baselines (issue 3, Measure).

#include "estimation/dataset.hpp"
#include "estimation/linear_baseline.hpp"
#include "estimation/metrics.hpp"
#include "estimation/model.hpp"
#include "estimation/template_baseline.hpp"

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace bws::app {

std::vector<estimation::Curve> predict_pairs(const estimation::LstmModel& model,
                                             const std::vector<estimation::CyclePair>& pairs,
                                             size_t* speed_clamped = nullptr);

nlohmann::json template_json(const estimation::TemplateBaseline& t);
std::optional<estimation::TemplateBaseline> template_from_provenance(const nlohmann::json& provenance);

struct AccuracyText {
  std::string text;     // tables for the terminal
  nlohmann::json json;  // the same figures
};
// A baseline's predictions for the same pairs, to be reported beside the LSTM.
struct BaselinePredictions {
  std::string key;    // JSON key and name in the comparison: "template", "linear"
  std::string title;  // table title, e.g. "per-speed template baseline"
  std::vector<estimation::Curve> curves;
};
BaselinePredictions template_predictions(const estimation::TemplateBaseline& t,
                                         const std::vector<estimation::CyclePair>& pairs);
BaselinePredictions linear_predictions(const estimation::LinearBaseline& b,
                                       const std::vector<estimation::CyclePair>& pairs);
// What the reports call a model: "LSTM", or "LSTM + linear skip" for one
// with a skip path (the shipped model), so a reader knows which was scored.
std::string model_label(const estimation::LstmModel& m);
// The model per speed, subject and profile; then for each baseline its tables
// and the paired per-cycle comparison model vs it. JSON keys stay "lstm" and
// "lstm_vs_KEY" whatever the label (scripts read them).
AccuracyText accuracy_report(const std::vector<estimation::CyclePair>& pairs,
                             const std::vector<estimation::Curve>& lstm,
                             const std::vector<BaselinePredictions>& baselines,
                             const estimation::ErrorOptions& options, const std::string& title,
                             const std::string& label = "LSTM");

}  // namespace bws::app
