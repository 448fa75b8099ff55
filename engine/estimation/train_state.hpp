#pragma once
// Internal to bws_estimation: everything a training run needs to continue
// where it stopped (checkpoint.cpp writes and reads it).

#include "estimation/training.hpp"

namespace bws::estimation {

struct TrainState {
  TrainOptions options;  // hyperparameters (callbacks and paths not stored)
  LstmModel model;       // current parameters + normalisation + speed range
  std::vector<float> opt_m, opt_v;  // momentum / Adam moments
  std::vector<float> best_params;
  std::vector<size_t> train_idx, val_idx;
  uint64_t dataset_pairs = 0;
  int epoch = 0;        // 0-based epoch in progress
  size_t batch_pos = 0; // next batch of that epoch
  uint64_t step = 0;    // optimiser steps done (Adam bias correction)
  double loss_sum = 0;  // this epoch's batch losses so far
  double best_val = 0;
  int best_epoch = 0, bad_epochs = 0;
  bool have_best = false;
  std::vector<EpochProgress> history;
};

void save_checkpoint(const TrainState& s, const std::string& path);
TrainState load_checkpoint(const std::string& path);

}  // namespace bws::estimation
