#pragma once
// Shared by `bws train` and `bws eval`: predictions of a model over dataset
// pairs, the template baseline stored in a model's provenance, and the
// accuracy report that compares the two (issue 3, Measure).

#include "estimation/dataset.hpp"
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
// LSTM per speed, subject and profile; the template baseline's overall line;
// and the paired per-cycle comparison LSTM vs template (when a template is given).
AccuracyText accuracy_report(const std::vector<estimation::CyclePair>& pairs,
                             const std::vector<estimation::Curve>& lstm,
                             const std::optional<estimation::TemplateBaseline>& baseline,
                             const estimation::ErrorOptions& options, const std::string& title);

}  // namespace bws::app
