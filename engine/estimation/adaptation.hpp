#pragma once
// Subject adaptation (docs/estimation.md "Adaptation"): a model trained on
// virtual subjects, corrected with a few recorded cycle pairs of the person
// it will be used on (cycle k's angles and a reference CoM height over k+1,
// e.g. `bws dataset from-kinematics` with a motion-capture pelvis channel).
//
// Only the output's offset is refitted, never the LSTM's weights: a handful
// of cycles cannot retrain 175,801 parameters without overfitting them, and
// on real data most of the error is an offset (where the reference point
// sits against the hip-joint centres the model was trained on, 9.4 cm on
// gaittoolbox S02; docs/estimation-results.md).
//   Offset: one number, the mean residual over every point of every pair,
//           added to the output mean (any model).
//   Curve:  the mean residual at each of the 100 points, added to the linear
//           skip path's intercept (a model without a skip path gets one with
//           zero weights, so the file becomes version 2).
// Residuals are in the model's output unit (CoM height / body height), so a
// correction carries over between people of different heights.

#include "estimation/dataset.hpp"
#include "estimation/model.hpp"

#include <string>
#include <vector>

namespace bws::estimation {

enum class AdaptMode { Offset, Curve };
const char* adapt_mode_name(AdaptMode m);  // "offset", "curve"

struct Adaptation {
  LstmModel model;              // the adapted model; its provenance lists the adaptation
  double offset_mm = 0;         // mean correction, at the pairs' mean body height
  double rmse_before_mm = 0;    // on the adaptation pairs themselves (in-sample)
  double rmse_after_mm = 0;
  size_t pairs = 0;
};

// The mean of com_next - predicted at each of the 100 points over the pairs
// (body heights): what an adaptation adds, for any predictor's curves (the
// offset mode adds its mean over the points). Sizes must agree.
std::vector<double> mean_residual(const std::vector<CyclePair>& pairs, const std::vector<Curve>& predicted);

// Throws bws::Error for no pairs or a pair with a non-finite value (both
// starting with `source` and naming the pair), or a model whose shape is not
// that of cycle pairs. source: what the pairs came from (a file name), also
// recorded in the provenance.
Adaptation adapt(const LstmModel& m, const std::vector<CyclePair>& pairs, AdaptMode mode, const std::string& source);

}  // namespace bws::estimation
