// Subject adaptation: a known offset (and offset curve) added to what a model
// predicts is recovered exactly, the result is recorded in the provenance and
// survives the model file; bad input is refused naming the source and pair.
#include "core/error.hpp"
#include "estimation/adaptation.hpp"
#include "estimation/features.hpp"
#include "estimation/model_file.hpp"
#include "estimation/predictor.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

#include "synthetic.hpp"

namespace bws::estimation {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The pairs of d with com_next replaced by what m predicts plus `shift(t)`:
// the residual adaptation should find is exactly shift.
template <class Shift>
std::vector<CyclePair> shifted_truth(const LstmModel& m, const Dataset& d, Shift shift) {
  LstmPredictor p(m);
  std::vector<float> x(kCyclePoints * kInputFeatures);
  std::vector<CyclePair> out = d.pairs;
  for (size_t k = 0; k < out.size(); ++k) {
    pair_features(out[k], k, x.data());
    p.predict(x.data(), out[k].com_next.data());
    for (size_t t = 0; t < kCyclePoints; ++t) out[k].com_next[t] += static_cast<float>(shift(t));
  }
  return out;
}

std::vector<float> predict(const LstmModel& m, const CyclePair& pair) {
  LstmPredictor p(m);
  std::vector<float> x(kCyclePoints * kInputFeatures), y(kCyclePoints);
  pair_features(pair, 0, x.data());
  p.predict(x.data(), y.data());
  return y;
}

TEST(Adaptation, OffsetModeFindsTheMeanResidualAndKeepsTheShape) {
  const Dataset d = test::synthetic_dataset(1, 6, 21);
  const LstmModel m = test::random_model(22);
  // 0.05 body heights (~9 cm, like the PELV marker on gaittoolbox S02) plus a
  // zero-mean wave that one offset cannot take out.
  auto shift = [](size_t t) { return 0.05 + 0.002 * std::sin(2 * kPi * double(t) / kCyclePoints); };
  const std::vector<CyclePair> pairs = shifted_truth(m, d, shift);
  const Adaptation a = adapt(m, pairs, AdaptMode::Offset, "s.bwsds");
  EXPECT_EQ(a.pairs, 6u);
  EXPECT_NEAR(a.model.out_mean[0], m.out_mean[0] + 0.05f, 2e-6);
  double height = 0;
  for (const auto& p : pairs) height += p.height_m;
  EXPECT_NEAR(a.offset_mm, 0.05 * height / 6 * 1e3, 0.01);
  // In-sample: before, the offset dominates; after, only the wave is left
  // (RMS of 0.002 sin = 0.00141 body heights).
  EXPECT_GT(a.rmse_before_mm, 70.0);
  EXPECT_NEAR(a.rmse_after_mm, 0.002 / std::sqrt(2.0) * height / 6 * 1e3, 0.02);
  // The LSTM's weights and the shape of its output are untouched.
  EXPECT_EQ(a.model.params, m.params);
  const auto y0 = predict(m, pairs[2]), y1 = predict(a.model, pairs[2]);
  for (size_t t = 0; t < kCyclePoints; ++t) EXPECT_NEAR(y1[t] - y0[t], 0.05f, 2e-6) << t;
  EXPECT_FALSE(a.model.skip.present());
}

TEST(Adaptation, CurveModeFindsTheResidualAtEveryPointWithAndWithoutASkipPath) {
  const Dataset d = test::synthetic_dataset(2, 5, 23);
  auto shift = [](size_t t) { return 0.03 + 0.004 * std::cos(4 * kPi * double(t) / kCyclePoints); };
  for (bool has_skip : {false, true}) {
    const LstmModel m = has_skip ? test::with_skip(test::random_model(24), test::synthetic_dataset(3, 10, 25))
                                 : test::random_model(24);
    const std::vector<CyclePair> pairs = shifted_truth(m, d, shift);
    const Adaptation a = adapt(m, pairs, AdaptMode::Curve, "s.bwsds");
    ASSERT_TRUE(a.model.skip.present()) << has_skip;
    EXPECT_LT(a.rmse_after_mm, 0.01) << has_skip;  // the residual was the same curve on every pair
    for (size_t k = 0; k < pairs.size(); ++k) {
      const auto y = predict(a.model, pairs[k]);
      for (size_t t = 0; t < kCyclePoints; ++t) ASSERT_NEAR(y[t], pairs[k].com_next[t], 3e-6) << has_skip << " " << k << " " << t;
    }
    if (has_skip) {
      EXPECT_EQ(a.model.skip.weights, m.skip.weights);  // only the intercept moves
    } else {
      for (float w : a.model.skip.weights) ASSERT_EQ(w, 0.0f);
    }
    // It saves (version 2) and reloads with the same predictions.
    const std::string path = test::temp_path(has_skip ? "adapted_skip.bwsm" : "adapted.bwsm");
    save_model(a.model, path);
    const LstmModel r = load_model(path);
    EXPECT_EQ(predict(r, pairs[0]), predict(a.model, pairs[0]));
  }
}

TEST(Adaptation, IsRecordedInTheProvenanceOneAfterTheOther) {
  const Dataset d = test::synthetic_dataset(1, 4, 26);
  LstmModel m = test::random_model(27);
  m.provenance_json = R"({"seed":27})";
  const auto pairs = shifted_truth(m, d, [](size_t) { return 0.01; });
  const Adaptation a = adapt(m, pairs, AdaptMode::Offset, "first.bwsds");
  const Adaptation b = adapt(a.model, pairs, AdaptMode::Curve, "second.bwsds");
  const auto prov = nlohmann::json::parse(b.model.provenance_json);
  EXPECT_EQ(prov.at("seed"), 27);
  ASSERT_EQ(prov.at("adaptations").size(), 2u);
  EXPECT_EQ(prov["adaptations"][0].at("mode"), "offset");
  EXPECT_EQ(prov["adaptations"][0].at("source"), "first.bwsds");
  EXPECT_EQ(prov["adaptations"][0].at("pairs"), 4);
  EXPECT_NEAR(prov["adaptations"][0].at("offset_norm").get<double>(), 0.01, 1e-6);
  EXPECT_EQ(prov["adaptations"][1].at("mode"), "curve");
  EXPECT_NEAR(prov["adaptations"][1].at("offset_norm").get<double>(), 0.0, 1e-6);  // nothing left to correct
  EXPECT_EQ(prov["adaptations"][1].at("subjects"), nlohmann::json::array({0}));
}

TEST(Adaptation, BadInputIsRefusedNamingTheSourceAndPair) {
  const LstmModel m = test::random_model(28);
  try {
    adapt(m, {}, AdaptMode::Offset, "empty.bwsds");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "empty.bwsds: no cycle pairs to adapt on");
  }
  Dataset d = test::synthetic_dataset(1, 3, 29);
  d.pairs[1].com_next[40] = std::nanf("");
  try {
    adapt(m, d.pairs, AdaptMode::Curve, "s02.bwsds");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "s02.bwsds: pair 1: com_next[40] is nan");
  }
  const LstmModel two_outputs = LstmModel::zeros(LstmArchitecture{4, 1, 8, 2, 100});
  try {
    adapt(two_outputs, test::synthetic_dataset(1, 3, 30).pairs, AdaptMode::Offset, "s.bwsds");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "adapt: the model's shape (inputs 4, outputs 2, steps 100) is not that of cycle pairs (4, 1, 100)");
  }
}

}  // namespace
}  // namespace bws::estimation
