#include "estimation/training.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"
#include "core/version.hpp"
#include "estimation/cpu_check.hpp"
#include "estimation/features.hpp"
#include "estimation/linear_baseline.hpp"
#include "estimation/network.hpp"
#include "estimation/predictor.hpp"
#include "estimation/train_state.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <thread>

namespace bws::estimation {
namespace {

constexpr size_t S = kCyclePoints, I = kInputFeatures;

// Fisher-Yates with the epoch's own stream: the order of epoch e depends on
// (seed, e) only, which is what makes a checkpoint's random state three numbers.
std::vector<size_t> epoch_order(const std::vector<size_t>& idx, uint64_t seed, int epoch) {
  std::vector<size_t> v = idx;
  Rng r = Rng(seed).fork(0x6570000000ull + static_cast<uint64_t>(epoch));
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[r.next_u64() % i]);
  return v;
}

void check_indices(const Dataset& d, const std::vector<size_t>& idx, const char* what) {
  for (size_t i : idx) {
    if (i >= d.pairs.size())
      throw Error(std::string("training: ") + what + " index " + std::to_string(i) + " outside the dataset (" +
                  std::to_string(d.pairs.size()) + " pairs)");
    check_pair(d.pairs[i], i);
  }
}

// The skip path's curve for each pair in idx (pairs x S, zero elsewhere and
// everywhere without a skip path): the LSTM's target is com_next minus it.
std::vector<float> skip_outputs(const LstmModel& m, const Dataset& d, const std::vector<size_t>& idx) {
  std::vector<float> base(d.pairs.size() * S, 0.0f);
  if (!m.skip.present()) return base;
  const LinearBaseline b = LinearBaseline::from_skip(m.skip);
  std::vector<float> x(S * I);
  for (size_t k : idx) {
    pair_features(d.pairs[k], k, x.data());
    b.predict(x.data(), &base[k * S]);
  }
  return base;
}

LinearSkip fit_skip(const Dataset& d, const std::vector<size_t>& idx, double ridge) {
  std::vector<CyclePair> pairs;
  pairs.reserve(idx.size());
  for (size_t k : idx) pairs.push_back(d.pairs[k]);
  return LinearBaseline::fit(pairs, ridge).to_skip();
}

// Mean and sd of each input feature and of the target (after the skip path)
// over the training pairs.
void fit_normalisation(const Dataset& d, const std::vector<size_t>& idx, LstmModel& m) {
  const std::vector<float> base = skip_outputs(m, d, idx);
  double sx[I] = {}, sxx[I] = {}, sy = 0, syy = 0;
  float vmin = 1e30f, vmax = -1e30f;
  for (size_t k : idx) {
    const CyclePair& p = d.pairs[k];
    vmin = std::min(vmin, p.speed_mps);
    vmax = std::max(vmax, p.speed_mps);
    for (size_t t = 0; t < S; ++t) {
      const double x[I] = {p.leg_ratio, p.speed_mps, p.hip_flexion_deg[t], p.knee_flexion_deg[t]};
      for (size_t f = 0; f < I; ++f) {
        sx[f] += x[f];
        sxx[f] += x[f] * x[f];
      }
      const double y = double(p.com_next[t]) - base[k * S + t];
      sy += y;
      syy += y * y;
    }
  }
  const double n = double(idx.size() * S);
  // A feature that does not vary in the training set (one subject, one
  // speed) keeps sd 1 rather than dividing by ~0.
  auto sd = [&](double s, double ss) {
    const double v = std::max(0.0, ss / n - (s / n) * (s / n));
    return v > 1e-12 ? static_cast<float>(std::sqrt(v)) : 1.0f;
  };
  for (size_t f = 0; f < I; ++f) {
    m.in_mean[f] = static_cast<float>(sx[f] / n);
    m.in_sd[f] = sd(sx[f], sxx[f]);
  }
  m.out_mean[0] = static_cast<float>(sy / n);
  m.out_sd[0] = sd(sy, syy);
  m.speed_min_mps = vmin;
  m.speed_max_mps = vmax;
}

// One slice of a batch: its own network, gathered inputs and gradient.
struct Slice {
  std::unique_ptr<Network<float>> net;
  std::vector<float> x, y, out, grad;
  double loss = 0;
  size_t n = 0;
};

class Trainer {
 public:
  Trainer(const Dataset& d, TrainState& s) : d_(d), s_(s) {
    const auto& m = s.model;
    xn_.resize(d.pairs.size() * S * I);
    yn_.resize(d.pairs.size() * S);
    std::vector<char> used(d.pairs.size(), 0);
    std::vector<size_t> used_idx;
    for (size_t k : s.train_idx) used[k] = 1;
    for (size_t k : s.val_idx) used[k] = 1;
    for (size_t k = 0; k < d.pairs.size(); ++k)
      if (used[k]) used_idx.push_back(k);
    base_ = skip_outputs(m, d, used_idx);
    for (size_t k : used_idx) {
      pair_features(d.pairs[k], k, &xn_[k * S * I]);
      for (size_t j = 0; j < S * I; ++j) xn_[k * S * I + j] = (xn_[k * S * I + j] - m.in_mean[j % I]) / m.in_sd[j % I];
      for (size_t t = 0; t < S; ++t)
        yn_[k * S + t] = (d.pairs[k].com_next[t] - base_[k * S + t] - m.out_mean[0]) / m.out_sd[0];
    }
    slice_cap_ = (static_cast<size_t>(s.options.batch) + kSlices - 1) / kSlices;
    for (auto& sl : slices_) {
      sl.net = std::make_unique<Network<float>>(s.options.arch, static_cast<int>(slice_cap_));
      sl.x.resize(slice_cap_ * S * I);
      sl.y.resize(slice_cap_ * S);
      sl.out.resize(slice_cap_ * S);
      sl.grad.resize(m.params.size());
    }
    grad_.resize(m.params.size());
  }

  // Runs the batch `pairs[0..n)` split into kSlices fixed slices. With grad:
  // grad_ = sum of the slices' gradients in slice order; returns the loss.
  double run(const size_t* pairs, size_t n, bool with_grad) {
    const size_t per = (n + kSlices - 1) / kSlices;
    const float denom = static_cast<float>(n * S);
    auto work = [&](int k) {
      Slice& sl = slices_[static_cast<size_t>(k)];
      const size_t b0 = std::min(n, static_cast<size_t>(k) * per), b = std::min(n, b0 + per) - b0;
      sl.n = b;
      sl.loss = 0;
      if (b == 0) return;
      for (size_t t = 0; t < S; ++t)
        for (size_t j = 0; j < b; ++j) {
          const size_t p = pairs[b0 + j];
          std::copy_n(&xn_[(p * S + t) * I], I, &sl.x[(t * b + j) * I]);
          sl.y[t * b + j] = yn_[p * S + t];
        }
      if (with_grad) {
        std::fill(sl.grad.begin(), sl.grad.end(), 0.0f);
        sl.loss = sl.net->loss_and_gradient(s_.model.params.data(), sl.x.data(), sl.y.data(), static_cast<int>(b),
                                            denom, sl.grad.data());
      } else {
        sl.net->forward(s_.model.params.data(), sl.x.data(), static_cast<int>(b), sl.out.data());
      }
    };
    const int threads = std::clamp(threads_, 1, kSlices);
    std::vector<std::thread> helpers;
    for (int k = 1; k < kSlices; ++k)
      if (k % threads != 0) helpers.emplace_back(work, k);
    for (int k = 0; k < kSlices; ++k)
      if (k % threads == 0) work(k);
    for (auto& h : helpers) h.join();
    double loss = 0;
    if (with_grad) {
      std::copy(slices_[0].grad.begin(), slices_[0].grad.end(), grad_.begin());
      for (size_t k = 1; k < kSlices; ++k)
        for (size_t i = 0; i < grad_.size(); ++i) grad_[i] += slices_[k].grad[i];
      for (const auto& sl : slices_) loss += sl.loss;
    }
    return loss;
  }

  void step() {
    const auto& o = s_.options;
    auto& w = s_.model.params;
    ++s_.step;
    if (o.optimiser == Optimiser::Sgd) {
      for (size_t i = 0; i < w.size(); ++i) {
        const float g = grad_[i] + o.weight_decay * w[i];
        s_.opt_m[i] = o.momentum * s_.opt_m[i] + g;
        w[i] -= o.learning_rate * s_.opt_m[i];
      }
    } else {
      const float c1 = 1.0f - static_cast<float>(std::pow(double(o.adam_beta1), double(s_.step)));
      const float c2 = 1.0f - static_cast<float>(std::pow(double(o.adam_beta2), double(s_.step)));
      for (size_t i = 0; i < w.size(); ++i) {
        const float g = grad_[i] + o.weight_decay * w[i];
        s_.opt_m[i] = o.adam_beta1 * s_.opt_m[i] + (1 - o.adam_beta1) * g;
        s_.opt_v[i] = o.adam_beta2 * s_.opt_v[i] + (1 - o.adam_beta2) * g * g;
        w[i] -= o.learning_rate * (s_.opt_m[i] / c1) / (std::sqrt(s_.opt_v[i] / c2) + o.adam_eps);
      }
    }
  }

  // Validation RMSE in mm, batched through the same slices (forward only).
  double validation_rmse_mm() {
    const auto& v = s_.val_idx;
    const size_t B = static_cast<size_t>(s_.options.batch);
    const auto& m = s_.model;
    double se = 0;
    for (size_t b0 = 0; b0 < v.size(); b0 += B) {
      const size_t n = std::min(B, v.size() - b0);
      run(&v[b0], n, false);
      const size_t per = (n + kSlices - 1) / kSlices;
      for (size_t k = 0; k < kSlices; ++k) {
        const Slice& sl = slices_[k];
        for (size_t j = 0; j < sl.n; ++j) {
          const size_t pi = v[b0 + k * per + j];
          const CyclePair& p = d_.pairs[pi];
          for (size_t t = 0; t < S; ++t) {
            const double y = base_[pi * S + t] + m.out_mean[0] + m.out_sd[0] * sl.out[t * sl.n + j];
            const double e = (y - p.com_next[t]) * p.height_m * 1e3;
            se += e * e;
          }
        }
      }
    }
    return std::sqrt(se / double(v.size() * S));
  }

  int threads_ = 2;

 private:
  const Dataset& d_;
  TrainState& s_;
  std::vector<float> xn_, yn_, grad_;
  std::vector<float> base_;  // the skip path's curve per pair (zeros without one)
  size_t slice_cap_ = 0;
  std::array<Slice, kSlices> slices_;
};

std::string provenance(const Dataset& d, const TrainState& s, const TrainResult& r) {
  const auto& o = s.options;
  nlohmann::json j;
  j["dataset_hash"] = o.dataset_hash;
  try {
    j["dataset_header"] = nlohmann::json::parse(d.header_json);
  } catch (const nlohmann::json::exception&) {
    j["dataset_header"] = d.header_json;
  }
  j["seed"] = o.seed;
  j["hyperparameters"] = {{"optimiser", o.optimiser == Optimiser::Adam ? "adam" : "sgd"},
                          {"learning_rate", o.learning_rate}, {"momentum", o.momentum},
                          {"weight_decay", o.weight_decay}, {"batch", o.batch}, {"epochs", o.epochs},
                          {"patience", o.patience}, {"init_sd", o.init_sd}, {"loss", "mse"},
                          {"slices", kSlices}, {"linear_skip", o.linear_skip}};
  if (o.linear_skip) j["hyperparameters"]["skip_ridge"] = o.skip_ridge;
  j["split"] = {{"train_pairs", s.train_idx.size()}, {"validation_pairs", s.val_idx.size()},
                {"train_subjects", subjects_of(d, s.train_idx)}, {"validation_subjects", subjects_of(d, s.val_idx)}};
  j["final_metrics"] = {{"epochs_run", r.epochs_run}, {"best_epoch", r.best_epoch},
                        {"best_val_rmse_mm", r.best_val_rmse_mm},
                        {"final_train_loss", r.history.empty() ? 0.0 : r.history.back().train_loss}};
  j["software"] = {{"version", kVersion}, {"git", kGitRevision}, {"kernels", kernel_isa()}};
  return j.dump();
}

TrainResult run_training(const Dataset& d, TrainState& s, const TrainOptions& o) {
  require_cpu_features();
  Trainer tr(d, s);
  tr.threads_ = o.threads;
  const auto t0 = std::chrono::steady_clock::now();
  const double elapsed_before = s.history.empty() ? 0.0 : s.history.back().elapsed_s;
  const int epoch_start = s.epoch;
  const size_t B = static_cast<size_t>(s.options.batch), n = s.train_idx.size();
  const size_t nb = (n + B - 1) / B;
  TrainResult r;
  auto elapsed = [&] {
    return elapsed_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  bool stop_early = false;
  for (; s.epoch < s.options.epochs && !stop_early; ++s.epoch) {
    const auto order = epoch_order(s.train_idx, s.options.seed, s.epoch);
    for (; s.batch_pos < nb; ++s.batch_pos) {
      if (o.stop && o.stop->load()) {
        if (!o.checkpoint_path.empty()) save_checkpoint(s, o.checkpoint_path);
        r.interrupted = true;
        break;
      }
      const size_t b0 = s.batch_pos * B;
      s.loss_sum += tr.run(&order[b0], std::min(B, n - b0), true);
      tr.step();
    }
    if (r.interrupted) break;
    EpochProgress p;
    p.epoch = s.epoch + 1;
    p.epochs = s.options.epochs;
    p.train_loss = s.loss_sum / double(nb);
    p.val_rmse_mm = s.val_idx.empty() ? std::nan("") : tr.validation_rmse_mm();
    p.elapsed_s = elapsed();
    const double per_epoch = (p.elapsed_s - elapsed_before) / double(s.epoch + 1 - epoch_start);
    p.remaining_s = per_epoch * double(s.options.epochs - s.epoch - 1);
    s.history.push_back(p);
    s.batch_pos = 0;
    s.loss_sum = 0;
    if (!s.val_idx.empty()) {
      if (!s.have_best || p.val_rmse_mm < s.best_val) {
        s.have_best = true;
        s.best_val = p.val_rmse_mm;
        s.best_epoch = p.epoch;
        s.best_params = s.model.params;
        s.bad_epochs = 0;
      } else if (s.options.patience > 0 && ++s.bad_epochs >= s.options.patience) {
        stop_early = true;
        r.early_stopped = true;
      }
    }
    if (o.progress) o.progress(p);
  }
  r.history = s.history;
  r.epochs_run = static_cast<int>(s.history.size());
  r.model = s.model;
  if (s.have_best) {
    r.model.params = s.best_params;
    r.best_epoch = s.best_epoch;
    r.best_val_rmse_mm = s.best_val;
  } else {
    r.best_epoch = r.epochs_run;
    r.best_val_rmse_mm = std::nan("");
  }
  r.model.provenance_json = provenance(d, s, r);
  return r;
}

}  // namespace

std::vector<int32_t> subjects_of(const Dataset& d, const std::vector<size_t>& idx) {
  std::vector<int32_t> s;
  for (size_t i : idx) s.push_back(d.pairs.at(i).subject);
  std::sort(s.begin(), s.end());
  s.erase(std::unique(s.begin(), s.end()), s.end());
  return s;
}

namespace {
std::vector<int32_t> shuffled_subjects(const Dataset& d, uint64_t seed) {
  std::vector<size_t> all(d.pairs.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::vector<int32_t> subj = subjects_of(d, all);
  Rng r = Rng(seed).fork(0x5375626aull);
  for (size_t i = subj.size(); i > 1; --i) std::swap(subj[i - 1], subj[r.next_u64() % i]);
  return subj;
}
std::vector<size_t> pairs_of(const Dataset& d, const std::vector<int32_t>& subjects) {
  std::vector<size_t> v;
  for (size_t i = 0; i < d.pairs.size(); ++i)
    if (std::find(subjects.begin(), subjects.end(), d.pairs[i].subject) != subjects.end()) v.push_back(i);
  return v;
}
}  // namespace

Split split_by_subject(const Dataset& d, uint64_t seed, double train_fraction, double validation_fraction) {
  if (d.pairs.empty()) throw Error("split_by_subject: empty dataset");
  const auto subj = shuffled_subjects(d, seed);
  const size_t n = subj.size();
  size_t n_train = std::max<size_t>(1, static_cast<size_t>(std::lround(train_fraction * double(n))));
  n_train = std::min(n_train, n);
  size_t n_val = std::min(n - n_train, static_cast<size_t>(std::lround(validation_fraction * double(n))));
  // From three subjects on, each set the fractions give a share gets at
  // least one, taken from training: early stopping needs a validation
  // subject and the test report a test subject, and rounding alone left one
  // of them empty up to five subjects (3 -> 2/0/1, 4 -> 3/1/0, 5 -> 4/1/0).
  if (n >= 3) {
    if (validation_fraction > 0 && n_val == 0) {
      n_val = 1;
      if (n_train + n_val > n) --n_train;
    }
    if (train_fraction + validation_fraction < 1.0 && n_train + n_val == n) --n_train;
  }
  Split s;
  s.train = pairs_of(d, {subj.begin(), subj.begin() + static_cast<long>(n_train)});
  s.validation = pairs_of(d, {subj.begin() + static_cast<long>(n_train), subj.begin() + static_cast<long>(n_train + n_val)});
  s.test = pairs_of(d, {subj.begin() + static_cast<long>(n_train + n_val), subj.end()});
  return s;
}

namespace {

// No subject may be in both sets: early stopping would see the training data.
void check_disjoint_subjects(const Dataset& d, const std::vector<size_t>& train_idx, const std::vector<size_t>& val_idx,
                             const std::string& prefix) {
  const auto t = subjects_of(d, train_idx);
  for (int32_t v : subjects_of(d, val_idx))
    if (std::binary_search(t.begin(), t.end(), v))
      throw Error(prefix + "subject " + std::to_string(v) + " is in both the training and validation sets");
}

}  // namespace

TrainResult train(const Dataset& d, const std::vector<size_t>& train_idx, const std::vector<size_t>& val_idx,
                  const TrainOptions& o) {
  if (d.pairs.empty()) throw Error("training: empty dataset");
  if (train_idx.empty()) throw Error("training: no training pairs");
  validate_architecture(o.arch);
  if (o.arch.inputs != kInputFeatures || o.arch.outputs != 1 || o.arch.steps != kCyclePoints)
    throw Error("training: cycle-pair data needs inputs 4, outputs 1, steps 100 (got " +
                std::to_string(o.arch.inputs) + ", " + std::to_string(o.arch.outputs) + ", " +
                std::to_string(o.arch.steps) + ")");
  if (o.batch < 1) throw Error("training: batch " + std::to_string(o.batch) + " must be >= 1");
  if (o.epochs < 1) throw Error("training: epochs " + std::to_string(o.epochs) + " must be >= 1");
  if (!(o.learning_rate > 0)) throw Error("training: learning rate must be > 0");
  check_indices(d, train_idx, "training");
  check_indices(d, val_idx, "validation");
  check_disjoint_subjects(d, train_idx, val_idx, "training: ");
  TrainState s;
  s.options = o;
  s.options.progress = nullptr;
  s.options.stop = nullptr;
  s.model = LstmModel::zeros(o.arch);
  Rng init = Rng(o.seed).fork(0x696e6974ull);
  s.model.init_gaussian(init, o.init_sd);
  if (o.linear_skip) s.model.skip = fit_skip(d, train_idx, o.skip_ridge);
  fit_normalisation(d, train_idx, s.model);
  s.opt_m.assign(s.model.params.size(), 0.0f);
  s.opt_v.assign(s.model.params.size(), 0.0f);
  s.best_params = s.model.params;
  s.train_idx = train_idx;
  s.val_idx = val_idx;
  s.dataset_pairs = d.pairs.size();
  return run_training(d, s, o);
}

TrainResult resume_training(const std::string& checkpoint, const Dataset& d, const TrainOptions& o) {
  TrainState s = load_checkpoint(checkpoint);
  if (s.dataset_pairs != d.pairs.size())
    throw Error("checkpoint " + checkpoint + ": was written for a dataset of " + std::to_string(s.dataset_pairs) +
                " pairs, this one has " + std::to_string(d.pairs.size()));
  if (!o.dataset_hash.empty() && !s.options.dataset_hash.empty() && o.dataset_hash != s.options.dataset_hash)
    throw Error("checkpoint " + checkpoint + ": dataset hash differs from the one it was trained on");
  check_indices(d, s.train_idx, "training");
  check_indices(d, s.val_idx, "validation");
  // A checkpoint's checksum proves it is whole, not that its state makes
  // sense: an empty training set trained on nothing ("loss -nan") and wrote
  // a model.
  const std::string where = "checkpoint " + checkpoint + ": ";
  const TrainOptions& so = s.options;
  if (s.train_idx.empty()) throw Error(where + "no training pairs");
  check_disjoint_subjects(d, s.train_idx, s.val_idx, where);
  if (!(std::isfinite(so.learning_rate) && so.learning_rate > 0) || !(so.momentum >= 0 && so.momentum < 1) ||
      !(std::isfinite(so.weight_decay) && so.weight_decay >= 0) || so.batch < 1 || so.epochs < 1 ||
      s.epoch < 0 || s.epoch > so.epochs)
    throw Error(where + "its optimiser state is not one training writes (learning rate " +
                std::to_string(so.learning_rate) + ", momentum " + std::to_string(so.momentum) + ", L2 " +
                std::to_string(so.weight_decay) + ", batch " + std::to_string(so.batch) + ", epoch " +
                std::to_string(s.epoch) + " of " + std::to_string(so.epochs) + ")");
  return run_training(d, s, o);
}

Accuracy evaluate(const LstmModel& m, const Dataset& d, const std::vector<size_t>& idx) {
  LstmPredictor pred(m);
  std::vector<float> x(S * I), y(S);
  Accuracy a;
  double se = 0;
  for (size_t k : idx) {
    const CyclePair& p = d.pairs.at(k);
    pair_features(p, k, x.data());
    pred.predict(x.data(), y.data());
    for (size_t t = 0; t < S; ++t) {
      const double e = (double(y[t]) - p.com_next[t]) * p.height_m * 1e3;
      se += e * e;
      a.max_abs_mm = std::max(a.max_abs_mm, std::fabs(e));
    }
  }
  a.pairs = idx.size();
  a.rmse_mm = idx.empty() ? 0.0 : std::sqrt(se / double(idx.size() * S));
  return a;
}

std::vector<FoldResult> cross_validate(const Dataset& d, int folds, const TrainOptions& o) {
  if (d.pairs.empty()) throw Error("cross_validate: empty dataset");
  const auto subj = shuffled_subjects(d, o.seed);
  if (folds < 2 || static_cast<size_t>(folds) > subj.size())
    throw Error("cross_validate: " + std::to_string(folds) + " folds for " + std::to_string(subj.size()) +
                " subjects (need 2..subjects)");
  std::vector<FoldResult> out;
  for (int f = 0; f < folds; ++f) {
    std::vector<int32_t> test, rest;
    for (size_t i = 0; i < subj.size(); ++i) (static_cast<int>(i % static_cast<size_t>(folds)) == f ? test : rest).push_back(subj[i]);
    const size_t n_val = rest.size() >= 2 ? std::max<size_t>(1, static_cast<size_t>(std::lround(0.15 * double(rest.size())))) : 0;
    const std::vector<int32_t> val(rest.begin(), rest.begin() + static_cast<long>(n_val));
    const std::vector<int32_t> tr(rest.begin() + static_cast<long>(n_val), rest.end());
    const auto ti = pairs_of(d, tr), vi = pairs_of(d, val), xi = pairs_of(d, test);
    TrainResult r = train(d, ti, vi, o);
    FoldResult fr;
    fr.fold = f;
    std::sort(test.begin(), test.end());
    fr.test_subjects = test;
    fr.validation = evaluate(r.model, d, vi);
    fr.test = evaluate(r.model, d, xi);
    fr.best_epoch = r.best_epoch;
    out.push_back(fr);
  }
  return out;
}

}  // namespace bws::estimation
