// bws train: train the CoM-height LSTM on a dataset (paper Table I defaults).
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/estimation_report.hpp"
#include "app/progress.hpp"
#include "core/error.hpp"
#include "estimation/dataset.hpp"
#include "estimation/linear_baseline.hpp"
#include "estimation/model_file.hpp"
#include "estimation/training.hpp"

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>

namespace bws::app {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_interrupt(int) { g_stop.store(true); }

std::vector<estimation::CyclePair> pick(const estimation::Dataset& d, const std::vector<size_t>& idx) {
  std::vector<estimation::CyclePair> out;
  out.reserve(idx.size());
  for (size_t i : idx) out.push_back(d.pairs[i]);
  return out;
}

}  // namespace

int cmd_train(const std::vector<std::string>& argv) {
  const Args args(
      "train",
      "Trains the CoM-height LSTM by backpropagation through time on a dataset (.bwsds).\n"
      "Subjects are split 70/15/15 into training, validation (early stopping) and test sets;\n"
      "the test report compares the LSTM with the per-speed template baseline, per cycle.\n"
      "Ctrl-C stops at the next batch and writes a resumable checkpoint (--checkpoint).",
      {
          {"out", "MODEL.bwsm", "model file to write (required unless --cv)", ""},
          {"optimiser", "NAME", "sgdm | adam", "sgdm"},
          {"lr", "X", "learning rate", "0.01"},
          {"momentum", "X", "SGD momentum", "0.9"},
          {"l2", "X", "L2 weight decay", "1e-4"},
          {"batch", "N", "mini-batch size", "30"},
          {"epochs", "N", "epochs", "100"},
          {"patience", "N", "early stopping: epochs without validation improvement (0 = off)", "10"},
          {"layers", "N", "LSTM layers", "2"},
          {"units", "N", "units per layer", "120"},
          {"init-sd", "X", "Gaussian initialisation sd", "0.1"},
          {"linear-skip", "", "add a linear skip path: a ridge map of cycle k fitted first, the LSTM learns its residual", ""},
          {"skip-ridge", "X", "ridge lambda of the skip path's fit", "1e-3"},
          {"seed", "N", "seed (initialisation, split, shuffling)", "1"},
          {"threads", "N", "worker threads (the result does not depend on it)", "2"},
          {"checkpoint", "PATH", "where an interrupted run saves its state", ""},
          {"resume", "PATH", "continue an interrupted run from its checkpoint", ""},
          {"cv", "K", "k-fold cross-validation by subject instead (prints per-fold figures)", ""},
      },
      {"DATASET"}, argv);
  if (args.print_help_if_requested()) return 0;
  if (!args.has("out") && !args.has("cv")) throw UsageError("train: --out MODEL.bwsm is required");
  const std::string& dataset_path = args.positional(0);
  const estimation::Dataset d = estimation::load_dataset(dataset_path);

  estimation::TrainOptions o;
  const std::string opt_name = args.str("optimiser");
  if (opt_name == "sgdm") o.optimiser = estimation::Optimiser::Sgd;
  else if (opt_name == "adam") o.optimiser = estimation::Optimiser::Adam;
  else throw UsageError("train: --optimiser must be sgdm or adam, got '" + opt_name + "'");
  // Ranges in which training means something (--momentum 5 or --l2 -1000
  // diverged to a loss of 1e15 and still wrote a model).
  o.learning_rate = static_cast<float>(args.number_in("lr", 1e-9, 10.0));
  o.momentum = static_cast<float>(args.number_in("momentum", 0.0, 0.999));
  o.weight_decay = static_cast<float>(args.number_in("l2", 0.0, 1.0));
  o.batch = static_cast<int>(args.integer("batch"));
  o.epochs = static_cast<int>(args.integer("epochs"));
  o.patience = static_cast<int>(args.integer("patience"));
  if (o.patience < 0) throw UsageError("train: --patience must be >= 0 (0 = off), got " + args.str("patience"));
  o.arch.layers = static_cast<int>(args.integer("layers"));
  o.arch.units = static_cast<int>(args.integer("units"));
  o.init_sd = static_cast<float>(args.number_in("init-sd", 1e-6, 10.0));
  o.linear_skip = args.flag("linear-skip");
  o.skip_ridge = args.number("skip-ridge");
  if (args.has("skip-ridge") && !o.linear_skip) throw UsageError("train: --skip-ridge needs --linear-skip");
  const long seed = args.integer("seed");
  if (seed < 0) throw UsageError("train: --seed must be >= 0");
  o.seed = static_cast<uint64_t>(seed);
  o.threads = static_cast<int>(args.integer("threads"));
  if (o.threads < 1 || o.threads > 256) throw UsageError("train: --threads must be 1..256, got " + args.str("threads"));
  o.dataset_hash = estimation::dataset_hash(dataset_path);
  o.checkpoint_path = args.str("checkpoint");

  ProgressBar bar("epoch", 1);
  o.progress = [&](const estimation::EpochProgress& p) {
    char detail[96];
    std::snprintf(detail, sizeof detail, "loss %.5f  val %.2f mm", p.train_loss, p.val_rmse_mm);
    bar.update(p.epoch, p.epochs, detail, p.remaining_s);
  };

  if (args.has("cv")) {
    const long k = args.integer("cv");
    const auto folds = estimation::cross_validate(d, static_cast<int>(k), o);
    bar.finish();
    double sum = 0, worst = 0;
    std::printf("fold  test subjects  test RMSE mm  max mm  best epoch\n");
    for (const auto& f : folds) {
      std::printf("%4d  %13zu  %12.2f  %6.2f  %10d\n", f.fold, f.test_subjects.size(), f.test.rmse_mm,
                  f.test.max_abs_mm, f.best_epoch);
      sum += f.test.rmse_mm;
      worst = std::max(worst, f.test.max_abs_mm);
    }
    std::printf("mean test RMSE %.2f mm, max error %.2f mm over %zu folds\n", sum / folds.size(), worst, folds.size());
    return 0;
  }

  o.stop = &g_stop;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const estimation::Split split = estimation::split_by_subject(d, o.seed);
  if (!args.has("resume") && (split.validation.empty() || split.test.empty()))
    throw Error(dataset_path + ": " + std::to_string(estimation::subjects_of(d, split.train).size() +
                                                     estimation::subjects_of(d, split.validation).size() +
                                                     estimation::subjects_of(d, split.test).size()) +
                " subject(s): the 70/15/15 split by subject leaves no " +
                (split.validation.empty() ? "validation" : "test") +
                " subject (early stopping and the test report need at least 3 subjects)");
  estimation::TrainResult r = args.has("resume") ? estimation::resume_training(args.str("resume"), d, o)
                                                 : estimation::train(d, split.train, split.validation, o);
  bar.finish();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (r.interrupted) {
    if (o.checkpoint_path.empty()) {
      std::fprintf(stderr, "bws train: interrupted at epoch %d; no --checkpoint given, nothing saved\n", r.epochs_run);
    } else {
      std::fprintf(stderr, "bws train: interrupted at epoch %d; resume with: bws train %s --resume %s --out %s\n",
                   r.epochs_run, dataset_path.c_str(), o.checkpoint_path.c_str(), args.str("out").c_str());
    }
    return 130;
  }

  // Test report against the per-speed template of the training subjects (it
  // travels in the model's provenance so `bws eval` can repeat the comparison)
  // and against a linear map fitted on them.
  const auto train_pairs = pick(d, split.train);
  const auto baseline = estimation::TemplateBaseline::fit(train_pairs);
  nlohmann::json prov = nlohmann::json::parse(r.model.provenance_json);
  prov["template_baseline"] = template_json(baseline);
  prov["split"]["test_subjects"] = estimation::subjects_of(d, split.test);
  if (!split.test.empty()) {
    const auto test_pairs = pick(d, split.test);
    std::vector<BaselinePredictions> baselines{template_predictions(baseline, test_pairs)};
    // The linear map of the same training subjects: how much a model with no
    // memory explains (skipped on sets too small to fit its 23 features).
    if (train_pairs.size() > static_cast<size_t>(estimation::LinearBaseline::kFeatures))
      baselines.push_back(linear_predictions(estimation::LinearBaseline::fit(train_pairs), test_pairs));
    const AccuracyText report =
        accuracy_report(test_pairs, predict_pairs(r.model, test_pairs), baselines, {}, "held-out test subjects",
                        model_label(r.model));
    std::fputs(report.text.c_str(), stdout);
    prov["test_metrics"] = report.json;
  }
  r.model.provenance_json = prov.dump();
  estimation::save_model(r.model, args.str("out"));
  std::printf("epochs %d (best %d, validation RMSE %.2f mm%s)\n%s\n", r.epochs_run, r.best_epoch,
              r.best_val_rmse_mm, r.early_stopped ? ", stopped early" : "", args.str("out").c_str());
  return 0;
}

}  // namespace bws::app
