#pragma once
// Training the CoM-height LSTM in C++: BPTT (network.hpp), SGD with momentum
// (paper Table I: lr 0.01, momentum 0.9, L2 1e-4, batch 30, 100 epochs,
// Gaussian initialisation) or Adam, MSE loss on normalised targets,
// normalisation from the training set, early stopping on validation RMSE
// (best model kept), subject-wise splits and k-fold cross-validation.
//
// Determinism: every batch is cut into kSlices fixed slices whatever the
// thread count; each slice's gradient is computed by one thread and the slices
// are summed in slice order, so a seed gives the same model bit for bit on the
// same build with 1 or 2 threads. Shuffling uses Rng(seed).fork(epoch), so the
// random state of a checkpoint is (seed, epoch, batch).

#include "estimation/dataset.hpp"
#include "estimation/model.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace bws::estimation {

inline constexpr int kSlices = 2;  // fixed reduction order of a batch

enum class Optimiser { Sgd, Adam };

struct EpochProgress {
  int epoch = 0;  // 1-based, completed
  int epochs = 0;
  double train_loss = 0;   // mean normalised MSE over the epoch's batches
  double val_rmse_mm = 0;  // NaN without a validation set
  double elapsed_s = 0, remaining_s = 0;
};

struct TrainOptions {
  LstmArchitecture arch;
  Optimiser optimiser = Optimiser::Sgd;
  float learning_rate = 0.01f;
  float momentum = 0.9f;
  float weight_decay = 1e-4f;  // L2, added to the gradient of every parameter
  float adam_beta1 = 0.9f, adam_beta2 = 0.999f, adam_eps = 1e-8f;
  int batch = 30;
  int epochs = 100;
  int patience = 10;     // epochs without validation improvement; 0 = never stop early
  float init_sd = 0.1f;  // Gaussian initialisation N(0, init_sd)
  // A linear skip path (model.hpp): fitted by ridge regression on the
  // training pairs first; the LSTM then learns the residual. Off by default
  // (the paper's network alone).
  bool linear_skip = false;
  double skip_ridge = kSkipDefaultRidge;
  uint64_t seed = 1;
  int threads = 2;
  std::string dataset_hash;     // provenance only
  std::string checkpoint_path;  // written when *stop is seen; empty = none
  std::atomic<bool>* stop = nullptr;  // checked at every batch boundary
  std::function<void(const EpochProgress&)> progress;
};

struct TrainResult {
  LstmModel model;  // best validation epoch (or last, without validation)
  int epochs_run = 0;
  int best_epoch = 0;  // 1-based
  double best_val_rmse_mm = 0;
  bool early_stopped = false;
  bool interrupted = false;  // *stop was seen; checkpoint written if a path was given
  std::vector<EpochProgress> history;
};

struct Split {
  std::vector<size_t> train, validation, test;  // pair indices
};
// Subjects shuffled with Rng(seed) and cut train/validation/test (default
// 70/15/15 of the subjects, rounded; at least one training subject, and from
// three subjects on at least one validation and one test subject).
Split split_by_subject(const Dataset& d, uint64_t seed, double train_fraction = 0.70,
                       double validation_fraction = 0.15);
// Subject ids of the pairs in `idx`, sorted, unique.
std::vector<int32_t> subjects_of(const Dataset& d, const std::vector<size_t>& idx);

TrainResult train(const Dataset& d, const std::vector<size_t>& train_idx, const std::vector<size_t>& val_idx,
                  const TrainOptions& o);
// Continues a run from a checkpoint written on interruption. Hyperparameters,
// split and seed come from the checkpoint; o gives threads, stop, progress,
// checkpoint_path. The final model equals that of an uninterrupted run.
TrainResult resume_training(const std::string& checkpoint, const Dataset& d, const TrainOptions& o);

// RMSE (mm, i.e. normalised error x body height) of a model over pairs.
struct Accuracy {
  double rmse_mm = 0, max_abs_mm = 0;
  size_t pairs = 0;
};
Accuracy evaluate(const LstmModel& m, const Dataset& d, const std::vector<size_t>& idx);

struct FoldResult {
  int fold = 0;
  std::vector<int32_t> test_subjects;
  Accuracy validation, test;
  int best_epoch = 0;
};
// k-fold cross-validation by subject: subjects shuffled with Rng(o.seed) and
// dealt round-robin into `folds` folds; in each, the fold is the test set,
// 15 % of the remaining subjects (at least one) validate, the rest train.
std::vector<FoldResult> cross_validate(const Dataset& d, int folds, const TrainOptions& o);

}  // namespace bws::estimation
