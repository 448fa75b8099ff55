// The fast predictor against the scalar reference, features, bad input.
#include "core/error.hpp"
#include "core/rng.hpp"
#include "estimation/features.hpp"
#include "estimation/network.hpp"
#include "estimation/predictor.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "synthetic.hpp"

namespace bws::estimation {
namespace {

TEST(Predictor, MatchesScalarReference) {
  const LstmModel m = test::random_model(11);
  LstmPredictor fast(m);
  ReferencePredictor ref(m);
  const Dataset d = test::synthetic_dataset(2, 3, 5);
  std::vector<float> x(kCyclePoints * kInputFeatures), a(kCyclePoints), b(kCyclePoints);
  for (size_t k = 0; k < d.pairs.size(); ++k) {
    pair_features(d.pairs[k], k, x.data());
    const PredictInfo info = fast.predict(x.data(), a.data());
    EXPECT_FALSE(info.speed_clamped);
    ref.predict(x.data(), b.data());
    // Tolerance: different activations (reference: std::tanh/std::exp;
    // kernel: Eigen's rational ptanh, a few ulp) and another summation
    // order. Measured max 6e-8 (1 ulp of an output ~0.53; outputs have sd
    // 0.01); asserted 5e-7 (5e-5 of the sd).
    double max_diff = 0;
    for (int i = 0; i < kCyclePoints; ++i) max_diff = std::max(max_diff, double(std::fabs(a[static_cast<size_t>(i)] - b[static_cast<size_t>(i)])));
    EXPECT_LT(max_diff, 5e-7) << "pair " << k;
    // The output really depends on the input (not a constant).
    EXPECT_GT(std::fabs(a[10] - a[60]), 1e-5);
  }
}

// Units not a multiple of the packet size (13 -> padded to 16, with AVX2's
// P = 8 and SSE's P = 4 alike), an odd unit count (the k loop's tail),
// three layers, two outputs, a short sequence: the padding must not leak
// into the result.
TEST(Predictor, OddArchitectureMatchesScalarReference) {
  const LstmArchitecture arch{4, 3, 13, 2, 17};
  LstmModel m = LstmModel::zeros(arch);
  Rng r(15);
  m.init_gaussian(r, 0.4f);
  m.out_mean = {0.5f, -1.0f};
  m.out_sd = {0.1f, 2.0f};
  LstmPredictor fast(m);
  ReferencePredictor ref(m);
  EXPECT_EQ(fast.weight_bytes(), (3u * 4 * 16 * 13 + 3u * 4 * 16 + 4u * 16 * 4 + 2u * 4 * 16 * 16 + 2u * 16 + 2u) * 4);
  std::vector<float> x(17 * 4), a(34), b(34);
  for (size_t k = 0; k < x.size(); ++k) x[k] = static_cast<float>(std::sin(0.7 * double(k)) * 2.0);
  fast.predict(x.data(), a.data());
  ref.predict(x.data(), b.data());
  double max_diff = 0;
  for (size_t k = 0; k < a.size(); ++k) max_diff = std::max(max_diff, double(std::fabs(a[k] - b[k])));
  // Outputs of order 1 (sd 0.1 and 2): measured max 1.8e-7, asserted 2e-6.
  EXPECT_LT(max_diff, 2e-6);
  EXPECT_GT(std::fabs(a[1] - a[33]), 1e-3);  // not a constant
}

// The inference kernel against the training forward pass (Network<float>,
// batch 1) on normalised data: same equations, different summation order
// and layout, so equal to float rounding (measured max 9.7e-8 on normalised
// outputs of spread > 1e-2; asserted 1e-6).
TEST(Predictor, KernelMatchesTrainingForward) {
  const LstmModel m = test::random_model(16);
  InferenceKernel kernel(m.arch, m.params.data());
  Network<float> net(m.arch, 1);
  std::vector<float> x(400), a(100), b(100);
  for (size_t k = 0; k < x.size(); ++k) x[k] = static_cast<float>(std::cos(0.31 * double(k)));
  kernel.run(x.data(), a.data());
  net.forward(m.params.data(), x.data(), 1, b.data());
  double max_diff = 0, spread = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    max_diff = std::max(max_diff, double(std::fabs(a[k] - b[k])));
    spread = std::max(spread, double(std::fabs(a[k] - a[0])));
  }
  EXPECT_LT(max_diff, 1e-6);
  EXPECT_GT(spread, 1e-2);
  EXPECT_EQ(kernel.state_bytes(), (480u * 100 + 120 * 100 + 120) * 4);
}

TEST(Predictor, DeterministicAndStateUnder1MB) {
  const LstmModel m = test::random_model(12);
  LstmPredictor p1(m), p2(m);
  const Dataset d = test::synthetic_dataset(1, 1, 6);
  std::vector<float> x(400), a(100), b(100), c(100);
  pair_features(d.pairs[0], 0, x.data());
  p1.predict(x.data(), a.data());
  p1.predict(x.data(), b.data());  // state fully reset between calls
  p2.predict(x.data(), c.data());
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
  EXPECT_LT(p1.state_bytes(), 1u << 20);
  EXPECT_EQ(p1.weight_bytes(), 175801u * 4);
}

// The linear skip path: the fast predictor and the scalar reference add it
// alike; with the LSTM's head zeroed the model IS the linear map; the skip
// sees the clamped speed too.
TEST(Predictor, LinearSkipIsAddedOnBothPathsAndIsTheLinearMap) {
  const Dataset d = test::synthetic_dataset(4, 6, 15);
  LstmModel m = test::with_skip(test::random_model(16), d);
  ASSERT_TRUE(m.skip.present());
  LstmPredictor fast(m);
  ReferencePredictor ref(m);
  const LinearBaseline lin = LinearBaseline::fit(d.pairs);
  std::vector<float> x(400), a(100), b(100), lstm_only(100);
  LstmModel plain = m;
  plain.skip = {};
  LstmPredictor no_skip(plain);
  for (size_t k = 0; k < d.pairs.size(); ++k) {
    pair_features(d.pairs[k], k, x.data());
    fast.predict(x.data(), a.data());
    ref.predict(x.data(), b.data());
    no_skip.predict(x.data(), lstm_only.data());
    const Curve l = lin.predict(d.pairs[k]);
    double fast_ref = 0, sum_err = 0;
    for (size_t i = 0; i < 100; ++i) {
      fast_ref = std::max(fast_ref, double(std::fabs(a[i] - b[i])));
      // skip + LSTM = the linear map + the same model without the skip.
      sum_err = std::max(sum_err, std::fabs(double(a[i]) - (double(l[i]) + lstm_only[i])));
    }
    // Same bound as MatchesScalarReference (outputs ~1.06 here: 2 ulp ~ 2.4e-7).
    EXPECT_LT(fast_ref, 5e-7) << "pair " << k;
    // Float skip weights against the double fit: measured ~1e-7.
    EXPECT_LT(sum_err, 1e-6) << "pair " << k;
  }
  // Head zeroed, out_mean 0: the prediction is the linear map alone.
  const ParamLayout lay = param_layout(m.arch);
  std::fill(m.params.begin() + static_cast<long>(lay.wy), m.params.end(), 0.0f);
  m.out_mean = {0.0f};
  LstmPredictor map_only(m);
  pair_features(d.pairs[3], 3, x.data());
  map_only.predict(x.data(), a.data());
  const Curve l = lin.predict(d.pairs[3]);
  for (size_t i = 0; i < 100; ++i) EXPECT_NEAR(a[i], l[i], 1e-6) << "point " << i;
  // Clamping: speed 2.5 predicts as 1.8 (the skip's speed and speed^2 too).
  for (int i = 0; i < 100; ++i) x[static_cast<size_t>(i * 4 + 1)] = 2.5f;
  EXPECT_TRUE(map_only.predict(x.data(), a.data()).speed_clamped);
  for (int i = 0; i < 100; ++i) x[static_cast<size_t>(i * 4 + 1)] = 1.8f;
  map_only.predict(x.data(), b.data());
  EXPECT_EQ(a, b);
  for (int i = 0; i < 100; ++i) x[static_cast<size_t>(i * 4 + 1)] = 1.0f;
  map_only.predict(x.data(), lstm_only.data());
  EXPECT_GT(std::fabs(lstm_only[50] - b[50]), 1e-5);  // and speed does move the map
}

TEST(Predictor, SpeedOutsideTrainedRangeIsClamped) {
  const LstmModel m = test::random_model(13);
  LstmPredictor p(m);
  const Dataset d = test::synthetic_dataset(1, 1, 7);
  std::vector<float> x(400), a(100), b(100);
  pair_features(d.pairs[0], 0, x.data());
  for (int i = 0; i < 100; ++i) x[static_cast<size_t>(i * 4 + 1)] = 2.5f;
  const PredictInfo info = p.predict(x.data(), a.data());
  EXPECT_TRUE(info.speed_clamped);
  EXPECT_FLOAT_EQ(info.speed_in_mps, 2.5f);
  EXPECT_FLOAT_EQ(info.speed_used_mps, 1.8f);
  for (int i = 0; i < 100; ++i) x[static_cast<size_t>(i * 4 + 1)] = 1.8f;
  EXPECT_FALSE(p.predict(x.data(), b.data()).speed_clamped);
  EXPECT_EQ(a, b);  // clamped == predicted at the range edge
}

TEST(Predictor, BadInput) {
  const LstmModel m = test::random_model(14);
  LstmPredictor p(m);
  std::vector<float> x(400, 1.0f), y;
  x[17 * 4 + 3] = std::nanf("");
  try {
    p.predict(x, y);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "LstmPredictor features: point 17 knee_flexion_deg is nan");
  }
  x[17 * 4 + 3] = 1.0f;
  x[2 * 4 + 1] = INFINITY;
  try {
    p.predict(x, y);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "LstmPredictor features: point 2 speed_mps is inf");
  }
  std::vector<float> shortx(396, 1.0f);
  try {
    p.predict(shortx, y);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "LstmPredictor: feature sequence has 396 values, expected 400 (100 points x 4 features)");
  }
  // Pair-level checks name the pair index and field.
  Dataset d = test::synthetic_dataset(1, 4, 8);
  d.pairs[3].hip_flexion_deg[42] = std::nanf("");
  try {
    pair_features(d.pairs[3], 3, x.data());
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "pair 3: hip_flexion_deg[42] is nan");
  }
  d.pairs[2].com_next[0] = -INFINITY;
  EXPECT_THROW(check_pair(d.pairs[2], 2), Error);
  d.pairs[1].speed_mps = 0;
  try {
    check_pair(d.pairs[1], 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "pair 1: speed_mps is 0.000000");
  }
}

}  // namespace
}  // namespace bws::estimation
