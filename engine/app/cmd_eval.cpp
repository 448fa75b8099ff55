// bws eval: accuracy of a CoM-height model on a dataset, against the template baseline
// (and, with --linear-baseline, a linear map fitted on a training dataset).
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/estimation_report.hpp"
#include "core/error.hpp"
#include "estimation/dataset.hpp"
#include "estimation/linear_baseline.hpp"
#include "estimation/model_file.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <set>

namespace bws::app {

namespace {

// The subject ids the model's split lists under `keys` ("train_subjects",
// "validation_subjects"); a model whose provenance lacks them is named.
std::set<int32_t> split_subjects(const nlohmann::json& prov, std::initializer_list<const char*> keys,
                                 const std::string& model_path) {
  std::set<int32_t> ids;
  for (const char* k : keys) {
    if (!prov.contains("split") || !prov["split"].contains(k) || !prov["split"][k].is_array())
      throw Error(model_path + ": the model's provenance has no split." + k +
                  ", so its own dataset cannot be told apart into trained and held-out subjects");
    for (int32_t s : prov["split"][k].get<std::vector<int32_t>>()) ids.insert(s);
  }
  return ids;
}

// The linear baseline fitted on TRAIN: on the model's own training dataset,
// on the subjects the model was trained on; on any other dataset, on all of
// it, which must share no subject id with the pairs it is scored on.
estimation::LinearBaseline linear_baseline_for(const std::string& train_path, const nlohmann::json& prov,
                                               const std::string& model_path,
                                               const std::vector<estimation::CyclePair>& scored) {
  estimation::Dataset t = estimation::load_dataset(train_path);
  if (prov.value("dataset_hash", std::string()) == estimation::dataset_hash(train_path)) {
    const std::set<int32_t> trained = split_subjects(prov, {"train_subjects"}, model_path);
    t.pairs.erase(std::remove_if(t.pairs.begin(), t.pairs.end(),
                                 [&](const auto& p) { return trained.count(p.subject) == 0; }),
                  t.pairs.end());
  }
  std::set<int32_t> fitted;
  for (const auto& p : t.pairs) fitted.insert(p.subject);
  for (const auto& p : scored)
    if (fitted.count(p.subject))
      throw Error(train_path + ": subject " + std::to_string(p.subject) +
                  " is also among the scored pairs: a baseline must not be scored on subjects it was fitted on "
                  "(give the datasets distinct subject ids, bws dataset cohort --first-id)");
  try {
    return estimation::LinearBaseline::fit(t.pairs);
  } catch (const Error& e) {
    throw Error(train_path + ": " + e.what());
  }
}

}  // namespace

int cmd_eval(const std::vector<std::string>& argv) {
  const Args args("eval",
                  "Reports a model's accuracy on a dataset, per speed, per subject and per profile: RMSE in\n"
                  "mm and as % of each cycle's reference CoM range, and the maximum error in mm; then the\n"
                  "per-speed template baseline stored with the model, and the paired per-cycle comparison.\n"
                  "On the model's own training dataset only its held-out test subjects are scored.\n"
                  "--linear-baseline fits a ridge regression from cycle k to cycle k+1 on TRAIN (its\n"
                  "training subjects, when TRAIN is the model's own dataset) and reports it the same way.",
                  {
                      {"remove-cycle-mean", "", "compare shapes only: subtract each cycle's mean (real data)", ""},
                      {"json", "FILE", "also write the figures as JSON", ""},
                      {"linear-baseline", "TRAIN.bwsds", "also compare with a linear map fitted on this dataset", ""},
                  },
                  {"MODEL", "DATASET"}, argv);
  if (args.print_help_if_requested()) return 0;
  const estimation::LstmModel model = estimation::load_model(args.positional(0));
  estimation::Dataset d = estimation::load_dataset(args.positional(1));
  const nlohmann::json prov = nlohmann::json::parse(model.provenance_json);
  std::string scope = "all subjects";
  if (prov.value("dataset_hash", std::string()) == estimation::dataset_hash(args.positional(1))) {
    // Never score a subject the model was trained or early-stopped on.
    const std::set<int32_t> seen = split_subjects(prov, {"train_subjects", "validation_subjects"}, args.positional(0));
    d.pairs.erase(std::remove_if(d.pairs.begin(), d.pairs.end(), [&](const auto& p) { return seen.count(p.subject) > 0; }),
                  d.pairs.end());
    scope = "held-out test subjects of the training dataset";
    if (d.pairs.empty()) throw Error(args.positional(1) + ": the model was trained on every subject of this dataset");
  }
  size_t clamped = 0;
  const auto lstm = predict_pairs(model, d.pairs, &clamped);
  if (clamped)
    std::fprintf(stderr, "bws eval: warning: %zu pairs have a speed outside the trained range %.2f..%.2f m/s (clamped)\n",
                 clamped, model.speed_min_mps, model.speed_max_mps);
  estimation::ErrorOptions eo;
  eo.remove_cycle_mean = args.flag("remove-cycle-mean");
  std::vector<BaselinePredictions> baselines;
  if (const auto t = template_from_provenance(prov))
    baselines.push_back(template_predictions(*t, d.pairs));
  if (args.has("linear-baseline"))
    baselines.push_back(
        linear_predictions(linear_baseline_for(args.str("linear-baseline"), prov, args.positional(0), d.pairs), d.pairs));
  const AccuracyText report = accuracy_report(d.pairs, lstm, baselines, eo, scope, model_label(model));
  std::fputs(report.text.c_str(), stdout);
  if (args.has("json")) {
    std::ofstream f(args.str("json"));
    f << report.json.dump(2) << "\n";
    if (!f) throw Error(args.str("json") + ": cannot write");
  }
  return 0;
}

}  // namespace bws::app
