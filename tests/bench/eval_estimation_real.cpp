// CoM-height prediction on real data: each gaittoolbox trial, e.g. S02 (Vicon-derived hip and
// knee flexion -> pairs, reference PELV_3), compared with the per-speed
// template baseline of a virtual training cohort and, when --model is given,
// with the LSTM, also after subject adaptation (estimation/adaptation.hpp)
// scored leave-one-pair-out: each pair is predicted by the model adapted on
// the other pairs of the recording. RMSE as % of range, raw and with the
// per-cycle mean removed.
//   eval_estimation_real DATA_REAL_DIR [--train FILE.bwsds] [--model FILE] [--csv OUT.csv]
// Without --train, the paper's 11 x 8 x 75 cohort (seed 1) is generated.
// Not a ctest test: it needs ../shared/data/real.
#include "gaittoolbox_trials.hpp"
#include "core/error.hpp"
#include "datasets/cohort.hpp"
#include "datasets/recorded.hpp"
#include "estimation/adaptation.hpp"
#include "estimation/features.hpp"
#include "estimation/metrics.hpp"
#include "estimation/model_file.hpp"
#include "estimation/predictor.hpp"
#include "estimation/template_baseline.hpp"

#include <cstdio>
#include <filesystem>
#include <string>

using namespace bws;
using namespace bws::estimation;

namespace {

// One trial: its pairs (both sides) against the template and, with a model,
// the LSTM, raw and adapted leave-one-pair-out.
void evaluate(const kinematics::GaittoolboxTrial& trial, const Dataset& train, const std::string& model_path,
              const std::string& csv) {
  std::printf("== %s, trial %s\n", trial.dir.c_str(), trial.name.c_str());
  Dataset real;
  real.header_json = "{}";
  for (Side side : kSides) {
    datasets::GaittoolboxInfo info;
    const Dataset d = datasets::dataset_from_gaittoolbox(trial, side, 0, &info);
    std::printf("%s side %s: %d cycles, %zu pairs; leg length %.3f m (HJC max at mid-stance), height %.3f m "
                "(leg / 0.530), speed %.2f m/s (pelvis path), PELV_3 - mean HJC height = %+.3f m\n",
                trial.name.c_str(), side == Side::Right ? "r" : "l", info.cycles, d.pairs.size(), info.leg_length_m, info.height_m,
                info.mean_speed_mps, info.pelv_above_hjc_m);
    real.pairs.insert(real.pairs.end(), d.pairs.begin(), d.pairs.end());
  }
  if (!csv.empty()) write_dataset_csv(csv, real);
  const auto tmpl = TemplateBaseline::fit(train.pairs);
  std::vector<std::pair<std::string, std::vector<Curve>>> predictors = {{"template", tmpl.predict(real.pairs)}};
  if (real.pairs.size() < 2) throw Error(trial.name + " gave " + std::to_string(real.pairs.size()) + " pairs; leave-one-out needs 2");
  {
    // The template given the same offset adaptation as the model below (the
    // mean residual of the other pairs), so the adapted figures compare fairly.
    const std::vector<Curve>& t = predictors[0].second;
    std::vector<Curve> shifted = t;
    for (size_t i = 0; i < real.pairs.size(); ++i) {
      std::vector<CyclePair> others = real.pairs;
      std::vector<Curve> their_template = t;
      others.erase(others.begin() + static_cast<long>(i));
      their_template.erase(their_template.begin() + static_cast<long>(i));
      double offset = 0;
      for (double r : mean_residual(others, their_template)) offset += r / kCyclePoints;
      for (float& v : shifted[i]) v = static_cast<float>(v + offset);
    }
    predictors.emplace_back("template adapted (offset, leave-one-pair-out)", shifted);
  }
  if (!model_path.empty()) {
    const LstmModel m = load_model(model_path);
    LstmPredictor p(m);
    std::vector<Curve> out(real.pairs.size());
    std::vector<float> f(kCyclePoints * kInputFeatures);
    for (size_t i = 0; i < real.pairs.size(); ++i) {
      pair_features(real.pairs[i], i, f.data());
      const PredictInfo info = p.predict(f.data(), out[i].data());
      if (info.speed_clamped)
        std::printf("  pair %zu: speed %.2f clamped to %.2f m/s\n", i, info.speed_in_mps, info.speed_used_mps);
    }
    predictors.emplace_back("lstm", out);
    for (AdaptMode mode : {AdaptMode::Offset, AdaptMode::Curve}) {
      std::vector<Curve> adapted(real.pairs.size());
      for (size_t i = 0; i < real.pairs.size(); ++i) {
        std::vector<CyclePair> others = real.pairs;
        others.erase(others.begin() + static_cast<long>(i));
        const Adaptation a = adapt(m, others, mode, trial.name + " without pair " + std::to_string(i));
        LstmPredictor pa(a.model);
        pair_features(real.pairs[i], i, f.data());
        pa.predict(f.data(), adapted[i].data());
      }
      predictors.emplace_back(std::string("lstm adapted (") + adapt_mode_name(mode) + ", leave-one-pair-out)", adapted);
    }
  }
  std::vector<std::vector<PairError>> raw_errors;
  for (const auto& [name, pred] : predictors) {
    for (bool remove_mean : {false, true}) {
      ErrorOptions o;
      o.remove_cycle_mean = remove_mean;
      const auto e = pair_errors(real.pairs, pred, o);
      if (!remove_mean) raw_errors.push_back(e);
      std::printf("%s", format_report(summarise(e), name + (remove_mean ? ", per-cycle mean removed" : ", raw")).c_str());
    }
  }
  // predictors: template, template adapted, then (with --model) lstm, lstm adapted offset, lstm adapted curve.
  if (raw_errors.size() == 5) {
    std::printf("%s", format_comparison(compare_paired(raw_errors[2], raw_errors[0]), "lstm", "template").c_str());
    std::printf("%s", format_comparison(compare_paired(raw_errors[3], raw_errors[1]), "lstm adapted (offset)",
                                        "template adapted (offset)").c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: eval_estimation_real DATA_REAL_DIR [--train FILE] [--model FILE] [--csv OUT]\n");
    return 2;
  }
  std::string train_path, model_path, csv;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--train") train_path = argv[i + 1];
    else if (a == "--model") model_path = argv[i + 1];
    else if (a == "--csv") csv = argv[i + 1];
  }
  try {
    Dataset train;
    if (!train_path.empty()) {
      train = load_dataset(train_path);
    } else {
      std::printf("generating the 11 x 8 x 75 training cohort (seed 1)...\n");
      train = datasets::make_cohort(datasets::CohortOptions{});
    }
    const auto trials = bench::gaittoolbox_trials(argv[1]);
    for (const auto& trial : trials) {
      // Several trials: OUT.csv becomes OUT-<trial>.csv for each.
      std::string out = csv;
      if (!csv.empty() && trials.size() > 1) {
        const std::filesystem::path p(csv);
        out = (p.parent_path() / (p.stem().string() + "-" + trial.name + p.extension().string())).string();
      }
      evaluate(trial, train, model_path, out);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "eval_estimation_real: %s\n", e.what());
    return 1;
  }
  return 0;
}
