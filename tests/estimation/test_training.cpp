// Training on synthetic data: it learns, it is reproducible bit for bit (also
// across thread counts), interrupt + resume equals an uninterrupted run,
// splits never share a subject.
#include "core/error.hpp"
#include "estimation/linear_baseline.hpp"
#include "estimation/model_file.hpp"
#include "estimation/train_state.hpp"
#include "estimation/training.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <atomic>
#include <cmath>
#include <functional>

#include "synthetic.hpp"

namespace bws::estimation {
namespace {

TrainOptions small_options() {
  TrainOptions o;
  o.arch.units = 12;
  o.arch.layers = 2;
  o.optimiser = Optimiser::Adam;
  o.learning_rate = 0.01f;
  o.batch = 10;
  o.epochs = 12;
  o.patience = 0;
  o.seed = 99;
  return o;
}

// RMSE (mm) of always predicting the training set's mean CoM/height.
double mean_predictor_rmse_mm(const Dataset& d, const std::vector<size_t>& train, const std::vector<size_t>& eval) {
  double s = 0;
  for (size_t k : train)
    for (float v : d.pairs[k].com_next) s += v;
  const double mean = s / double(train.size() * kCyclePoints);
  double se = 0;
  for (size_t k : eval)
    for (float v : d.pairs[k].com_next) se += std::pow((mean - v) * d.pairs[k].height_m * 1e3, 2);
  return std::sqrt(se / double(eval.size() * kCyclePoints));
}

TEST(Training, LearnsTheSyntheticFunction) {
  const Dataset d = test::synthetic_dataset(10, 16, 1);
  const Split s = split_by_subject(d, 5);
  ASSERT_FALSE(s.test.empty());
  TrainOptions o = small_options();
  std::vector<EpochProgress> seen;
  o.progress = [&](const EpochProgress& p) { seen.push_back(p); };
  const TrainResult r = train(d, s.train, s.validation, o);
  ASSERT_EQ(seen.size(), 12u);
  EXPECT_EQ(seen.back().epoch, 12);
  EXPECT_EQ(seen.back().remaining_s, 0.0);
  EXPECT_LT(seen.back().train_loss, seen.front().train_loss);
  const double base = mean_predictor_rmse_mm(d, s.train, s.test);
  const Accuracy a = evaluate(r.model, d, s.test);
  // The target's spread is ~15 mm; a trained model must cut the
  // mean-predictor's error on unseen subjects by at least 3x.
  EXPECT_LT(a.rmse_mm, base / 3) << "model " << a.rmse_mm << " mm, mean predictor " << base << " mm";
  EXPECT_GT(base, 5.0);
  EXPECT_NEAR(r.best_val_rmse_mm, evaluate(r.model, d, s.validation).rmse_mm, 1e-3);
  float vmin = 10, vmax = 0;  // the trained speed range is that of the training pairs
  for (size_t k : s.train) {
    vmin = std::min(vmin, d.pairs[k].speed_mps);
    vmax = std::max(vmax, d.pairs[k].speed_mps);
  }
  EXPECT_EQ(r.model.speed_min_mps, vmin);
  EXPECT_EQ(r.model.speed_max_mps, vmax);
  EXPECT_LT(vmin, 0.6f);
  EXPECT_GT(vmax, 1.6f);
}

TEST(Training, SameSeedSameBitsOnOneOrTwoThreads) {
  const Dataset d = test::synthetic_dataset(4, 10, 2);
  const Split s = split_by_subject(d, 1);
  TrainOptions o = small_options();
  o.epochs = 3;
  o.optimiser = Optimiser::Sgd;
  const TrainResult a = train(d, s.train, s.validation, o);
  const TrainResult b = train(d, s.train, s.validation, o);
  o.threads = 1;
  const TrainResult c = train(d, s.train, s.validation, o);
  EXPECT_EQ(a.model.params, b.model.params);
  EXPECT_EQ(a.model.params, c.model.params);
  o.seed = 100;
  const TrainResult e = train(d, s.train, s.validation, o);
  EXPECT_NE(a.model.params, e.model.params);
}

void interrupt_and_resume_gives_the_same_model(bool linear_skip) {
  const Dataset d = test::synthetic_dataset(5, 11, 3);  // 3 training subjects, 33 pairs: ragged last batch
  const Split s = split_by_subject(d, 2);
  TrainOptions o = small_options();
  o.epochs = 5;
  o.patience = 3;
  o.linear_skip = linear_skip;
  const TrainResult full = train(d, s.train, s.validation, o);

  std::atomic<bool> stop{false};
  TrainOptions oi = o;
  oi.stop = &stop;
  oi.checkpoint_path = test::temp_path("resume.ckpt");
  oi.progress = [&](const EpochProgress& p) {
    if (p.epoch == 2) stop = true;
  };
  const TrainResult part = train(d, s.train, s.validation, oi);
  EXPECT_TRUE(part.interrupted);
  EXPECT_EQ(part.epochs_run, 2);
  TrainOptions orr;  // hyperparameters come from the checkpoint
  const TrainResult rest = resume_training(oi.checkpoint_path, d, orr);
  EXPECT_FALSE(rest.interrupted);
  EXPECT_EQ(rest.epochs_run, full.epochs_run);
  EXPECT_EQ(rest.model.params, full.model.params);
  EXPECT_EQ(rest.best_epoch, full.best_epoch);
  ASSERT_EQ(rest.history.size(), full.history.size());
  for (size_t i = 0; i < full.history.size(); ++i) EXPECT_EQ(rest.history[i].train_loss, full.history[i].train_loss) << "epoch " << i + 1;
  // The trained model saves and reloads.
  EXPECT_EQ(rest.model.skip.weights, full.model.skip.weights);
  EXPECT_EQ(rest.model.skip.present(), linear_skip);
  const std::string mp = test::temp_path("trained.bwsm");
  save_model(rest.model, mp);
  EXPECT_EQ(load_model(mp).params, full.model.params);
  EXPECT_EQ(load_model(mp).skip.intercept, full.model.skip.intercept);
}

TEST(Training, InterruptAndResumeGivesTheSameModel) { interrupt_and_resume_gives_the_same_model(false); }
TEST(Training, InterruptAndResumeGivesTheSameModelWithALinearSkip) { interrupt_and_resume_gives_the_same_model(true); }

// A whole checkpoint whose state training never writes (hand-made: the
// checksum proves wholeness, not sense) is refused instead of resumed.
TEST(Training, ACheckpointWithAStateTrainingNeverWritesIsRefused) {
  const Dataset d = test::synthetic_dataset(4, 11, 3);
  const Split s = split_by_subject(d, 2);
  TrainOptions o = small_options();
  o.epochs = 3;
  std::atomic<bool> stop{false};
  o.stop = &stop;
  o.checkpoint_path = test::temp_path("crafted.ckpt");
  o.progress = [&](const EpochProgress& p) {
    if (p.epoch == 1) stop = true;
  };
  ASSERT_TRUE(train(d, s.train, s.validation, o).interrupted);
  const TrainState good = load_checkpoint(o.checkpoint_path);
  auto refusal = [&](const std::function<void(TrainState&)>& edit) {
    TrainState c = good;
    edit(c);
    const std::string p = test::temp_path("crafted_edit.ckpt");
    save_checkpoint(c, p);
    try {
      resume_training(p, d, TrainOptions{});
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(resumed)");
  };
  const std::string p = test::temp_path("crafted_edit.ckpt");
  EXPECT_EQ(refusal([](TrainState& c) { c.train_idx.clear(); }), "checkpoint " + p + ": no training pairs");
  EXPECT_EQ(refusal([&](TrainState& c) { c.val_idx.push_back(c.train_idx.front()); }).rfind("checkpoint " + p + ": subject ", 0),
            0u);
  EXPECT_NE(refusal([](TrainState& c) { c.options.learning_rate = -1; })
                .find(": its optimiser state is not one training writes (learning rate -1"),
            std::string::npos);
  EXPECT_NE(refusal([](TrainState& c) { c.epoch = -4; }).find("epoch -4 of 3"), std::string::npos);
}

// The linear skip path is the ridge map of the training pairs, fitted before
// the LSTM; the LSTM on top then beats both that map alone and the LSTM
// alone on unseen subjects (the synthetic target holds a speed x amplitude
// product that no linear map of the features does).
TEST(Training, LinearSkipIsFittedFirstAndTheLstmAddsToIt) {
  const Dataset d = test::synthetic_dataset(10, 16, 1);
  const Split s = split_by_subject(d, 5);
  TrainOptions o = small_options();
  o.linear_skip = true;
  o.epochs = 40;
  const TrainResult r = train(d, s.train, s.validation, o);
  std::vector<CyclePair> train_pairs;
  for (size_t k : s.train) train_pairs.push_back(d.pairs[k]);
  const LinearBaseline lin = LinearBaseline::fit(train_pairs);
  EXPECT_EQ(r.model.skip.weights, lin.to_skip().weights);
  EXPECT_EQ(r.model.skip.intercept, lin.to_skip().intercept);
  double se = 0;
  for (size_t k : s.test) {
    const Curve c = lin.predict(d.pairs[k]);
    for (size_t t = 0; t < kCyclePoints; ++t) se += std::pow((c[t] - d.pairs[k].com_next[t]) * d.pairs[k].height_m * 1e3, 2);
  }
  const double map_rmse = std::sqrt(se / double(s.test.size() * kCyclePoints));
  const Accuracy a = evaluate(r.model, d, s.test);
  o.linear_skip = false;
  const Accuracy alone = evaluate(train(d, s.train, s.validation, o).model, d, s.test);
  // Measured (release): skip + LSTM 0.73 mm, the map alone 0.83, the LSTM alone 1.08.
  EXPECT_LT(a.rmse_mm, 0.95 * map_rmse) << "skip + LSTM " << a.rmse_mm << " mm, map alone " << map_rmse << " mm";
  EXPECT_LT(a.rmse_mm, 0.8 * alone.rmse_mm) << "skip + LSTM " << a.rmse_mm << " mm, LSTM alone " << alone.rmse_mm << " mm";
  const auto prov = nlohmann::json::parse(r.model.provenance_json);
  EXPECT_EQ(prov.at("hyperparameters").at("linear_skip"), true);
  EXPECT_EQ(prov.at("hyperparameters").at("skip_ridge"), kSkipDefaultRidge);
}

TEST(Training, SplitsNeverShareASubject) {
  const Dataset d = test::synthetic_dataset(11, 3, 4);
  const Split s = split_by_subject(d, 7);
  const auto tr = subjects_of(d, s.train), va = subjects_of(d, s.validation), te = subjects_of(d, s.test);
  EXPECT_EQ(tr.size(), 8u);  // 70/15/15 of 11 subjects
  EXPECT_EQ(va.size(), 2u);
  EXPECT_EQ(te.size(), 1u);
  for (int32_t v : tr) {
    EXPECT_EQ(std::count(va.begin(), va.end(), v), 0);
    EXPECT_EQ(std::count(te.begin(), te.end(), v), 0);
  }
  EXPECT_EQ(s.train.size() + s.validation.size() + s.test.size(), d.pairs.size());

  TrainOptions o = small_options();
  o.arch.units = 4;
  o.epochs = 1;
  const Dataset d6 = test::synthetic_dataset(6, 3, 5);
  const auto folds = cross_validate(d6, 3, o);
  ASSERT_EQ(folds.size(), 3u);
  std::vector<int32_t> all;
  for (const auto& f : folds) {
    EXPECT_EQ(f.test_subjects.size(), 2u);
    EXPECT_EQ(f.test.pairs, 6u);
    EXPECT_GT(f.test.rmse_mm, 0.0);
    all.insert(all.end(), f.test_subjects.begin(), f.test_subjects.end());
  }
  std::sort(all.begin(), all.end());
  EXPECT_EQ(all, (std::vector<int32_t>{0, 1, 2, 3, 4, 5}));  // every subject tested exactly once
}

// Rounding 70/15/15 alone left a set empty up to five subjects; from three
// on, each set has a subject, and from six on the split is the rounding's.
TEST(Training, FromThreeSubjectsEverySetHasOne) {
  const std::vector<std::array<size_t, 3>> expected{
      {1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {2, 1, 1}, {3, 1, 1}, {4, 1, 1}, {5, 1, 1}, {6, 1, 1}, {8, 2, 1}, {28, 6, 6}};
  for (const auto& [n_train, n_val, n_test] : expected) {
    const size_t n = n_train + n_val + n_test;
    const Dataset d = test::synthetic_dataset(static_cast<int>(n), 2, 9);
    const Split s = split_by_subject(d, 3);
    EXPECT_EQ(subjects_of(d, s.train).size(), n_train) << n << " subjects";
    EXPECT_EQ(subjects_of(d, s.validation).size(), n_val) << n << " subjects";
    EXPECT_EQ(subjects_of(d, s.test).size(), n_test) << n << " subjects";
  }
}

TEST(Training, BadInput) {
  Dataset empty;
  try {
    train(empty, {}, {}, small_options());
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "training: empty dataset");
  }
  Dataset d = test::synthetic_dataset(2, 3, 6);
  d.pairs[4].knee_flexion_deg[99] = std::nanf("");
  try {
    train(d, {0, 1, 2, 3, 4, 5}, {}, small_options());
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "pair 4: knee_flexion_deg[99] is nan");
  }
  d = test::synthetic_dataset(2, 3, 6);
  try {
    train(d, {0, 1, 3}, {2}, small_options());
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "training: subject 0 is in both the training and validation sets");
  }
}

}  // namespace
}  // namespace bws::estimation
