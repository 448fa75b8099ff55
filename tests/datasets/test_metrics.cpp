// Template baseline = per-speed mean; metrics against hand-computed values.
#include "core/error.hpp"
#include "estimation/linear_baseline.hpp"
#include "estimation/metrics.hpp"
#include "estimation/template_baseline.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

namespace bws::estimation {
namespace {

CyclePair pair(int subject, float speed, float offset, SubjectProfile prof = SubjectProfile::Healthy) {
  CyclePair p;
  p.subject = subject;
  p.profile = prof;
  p.speed_mps = speed;
  p.height_m = 1.6f;
  p.leg_ratio = 0.53f;
  p.duration_s = p.next_duration_s = 1.0f;
  for (int j = 0; j < kCyclePoints; ++j) p.com_next[j] = 0.55f + 0.0001f * j + offset;
  return p;
}

TEST(TemplateBaseline, IsThePerSpeedMeanInterpolated) {
  std::vector<CyclePair> train = {pair(0, 0.4f, 0.0f), pair(1, 0.4f, 0.003f), pair(2, 0.4f, 0.006f),
                                  pair(0, 0.8f, 0.010f), pair(1, 0.8f, 0.020f)};
  const auto t = TemplateBaseline::fit(train);
  ASSERT_EQ(t.speeds().size(), 2u);
  EXPECT_EQ(t.counts()[0], 3u);
  for (int j = 0; j < kCyclePoints; ++j) {
    const double base = 0.55 + 0.0001 * j;
    EXPECT_NEAR(t.predict(0.4f)[j], base + 0.003, 1e-7);
    EXPECT_NEAR(t.predict(0.8f)[j], base + 0.015, 1e-7);
    EXPECT_NEAR(t.predict(0.6f)[j], base + 0.009, 1e-7);   // halfway
    EXPECT_NEAR(t.predict(0.2f)[j], base + 0.003, 1e-7);   // below range: nearest
    EXPECT_NEAR(t.predict(1.5f)[j], base + 0.015, 1e-7);   // above range: nearest
  }
  EXPECT_THROW(TemplateBaseline::fit({}), Error);
}

// Pairs whose next cycle is an exact linear function of the baseline's
// features (leg ratio, speed, speed^2, hip and knee flexion at every 10th point).
std::vector<CyclePair> linear_world(int n, uint32_t seed) {
  std::vector<CyclePair> out;
  uint32_t state = seed;
  auto next = [&state] {  // a small LCG: deterministic and enough for spread-out features
    state = state * 1664525u + 1013904223u;
    return static_cast<float>(state >> 8) / static_cast<float>(1u << 24);
  };
  for (int i = 0; i < n; ++i) {
    CyclePair p = pair(i, 0.4f + 1.4f * next(), 0.0f);
    p.leg_ratio = 0.49f + 0.08f * next();
    for (int j = 0; j < kCyclePoints; ++j) {
      p.hip_flexion_deg[j] = 30.0f * next() - 10.0f;
      p.knee_flexion_deg[j] = 60.0f * next();
    }
    for (int j = 0; j < kCyclePoints; ++j) {
      double y = 0.5 + 0.2 * (p.leg_ratio - 0.53) + 0.01 * p.speed_mps - 0.003 * p.speed_mps * p.speed_mps;
      y += 1e-4 * p.hip_flexion_deg[10 * (j % 10)] - 5e-5 * p.knee_flexion_deg[10 * ((j + 3) % 10)];
      p.com_next[j] = static_cast<float>(y);
    }
    out.push_back(p);
  }
  return out;
}

TEST(LinearBaseline, RecoversALinearNextCycleOnNewPairs) {
  const auto train = linear_world(200, 1), test = linear_world(50, 2);
  const auto b = LinearBaseline::fit(train, 0.0);
  EXPECT_EQ(b.training_pairs(), 200u);
  double worst = 0;
  for (const CyclePair& p : test) {
    const Curve c = b.predict(p);
    for (int j = 0; j < kCyclePoints; ++j) worst = std::max(worst, std::abs(double(c[j]) - p.com_next[j]));
  }
  EXPECT_LT(worst, 2e-6);  // float storage of features and targets; 2e-6 x 1.6 m = 3 um
  // The same pairs give the same bits.
  const Curve again = LinearBaseline::fit(train, 0.0).predict(test[0]), first = b.predict(test[0]);
  for (int j = 0; j < kCyclePoints; ++j) EXPECT_EQ(again[j], first[j]);
}

TEST(LinearBaseline, ARidgeShrinksTowardsTheTrainingMeanAndBadFitsAreRefused) {
  const auto train = linear_world(100, 3);
  const auto b = LinearBaseline::fit(train, 1e9);
  for (int j = 0; j < kCyclePoints; ++j) {
    double mean = 0;
    for (const CyclePair& p : train) mean += p.com_next[j] / train.size();
    EXPECT_NEAR(b.predict(train[0])[j], mean, 1e-7);
  }
  // One speed only: that feature carries nothing, and the fit still works.
  auto one_speed = train;
  for (auto& p : one_speed) p.speed_mps = 1.0f;
  EXPECT_NO_THROW(LinearBaseline::fit(one_speed));
  try {
    LinearBaseline::fit(linear_world(23, 4));
    ADD_FAILURE() << "23 pairs fitted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "linear baseline: 23 training pairs for 23 features: too few to fit");
  }
  try {
    LinearBaseline::fit(train, -1.0);
    ADD_FAILURE() << "negative ridge accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ridge -1.000000 must be a finite number >= 0"), std::string::npos) << e.what();
  }
}

TEST(Metrics, HandComputed) {
  // Pair 0: constant +1 mm/1.6 m error -> RMSE 1.6... no: 0.001 (normalised) x 1600 mm = 1.6 mm.
  // Reference range 0.0099 x 1600 = 15.84 mm -> 10.101 %.
  // Pair 1: alternating +-0.002 -> RMSE 3.2 mm, max 3.2 mm.
  std::vector<CyclePair> pairs = {pair(3, 1.0f, 0.0f), pair(4, 1.4f, 0.0f, SubjectProfile::HemiplegicIII)};
  std::vector<Curve> pred(2);
  for (int j = 0; j < kCyclePoints; ++j) {
    pred[0][j] = pairs[0].com_next[j] + 0.001f;
    pred[1][j] = pairs[1].com_next[j] + (j % 2 ? 0.002f : -0.002f);
  }
  const auto e = pair_errors(pairs, pred);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_NEAR(e[0].rmse_mm, 1.6, 2e-4);
  EXPECT_NEAR(e[0].max_abs_mm, 1.6, 2e-4);
  EXPECT_NEAR(e[0].range_mm, 15.84, 2e-3);
  EXPECT_NEAR(e[0].rmse_pct, 100.0 * 1.6 / 15.84, 2e-3);
  EXPECT_NEAR(e[1].rmse_mm, 3.2, 2e-4);
  EXPECT_NEAR(e[1].max_abs_mm, 3.2, 2e-4);
  // The constant offset vanishes with the per-cycle mean removed; the alternating error does not.
  ErrorOptions no_mean;
  no_mean.remove_cycle_mean = true;
  const auto m = pair_errors(pairs, pred, no_mean);
  EXPECT_NEAR(m[0].rmse_mm, 0.0, 2e-4);
  EXPECT_NEAR(m[1].rmse_mm, 3.2, 2e-4);

  const AccuracyReport r = summarise(e);
  EXPECT_EQ(r.overall.n, 2u);
  EXPECT_NEAR(r.overall.mean_rmse_mm, 2.4, 2e-4);
  EXPECT_NEAR(r.overall.max_abs_mm, 3.2, 2e-4);
  EXPECT_NEAR(r.overall.mean_rmse_pct, 0.5 * (100 * 1.6 / 15.84 + 100 * 3.2 / 15.84), 3e-3);
  ASSERT_EQ(r.per_speed.size(), 2u);
  EXPECT_EQ(r.per_speed[0].group, "1.00 m/s");
  EXPECT_EQ(r.per_speed[1].group, "1.40 m/s");
  EXPECT_EQ(r.per_subject[1].group, "subject 4");
  EXPECT_EQ(r.per_profile[1].group, "hemiplegic_III");
  EXPECT_NEAR(r.per_profile[1].mean_rmse_mm, 3.2, 2e-4);
  EXPECT_NE(format_report(r, "t").find("1.00 m/s"), std::string::npos);
  const auto j = nlohmann::json::parse(report_json(r));
  EXPECT_NEAR(j["overall"]["mean_rmse_mm"].get<double>(), 2.4, 2e-4);

  // Pooled by tenth of the cycle: both pairs err evenly, so every tenth is sqrt((1.6^2 + 3.2^2) / 2).
  for (double v : r.rmse_by_tenth_mm) EXPECT_NEAR(v, std::sqrt((1.6 * 1.6 + 3.2 * 3.2) / 2), 3e-4);
  ASSERT_EQ(j["rmse_by_tenth_mm"].size(), 10u);
  // An error at the start of the cycle only shows in the first tenth alone.
  std::vector<Curve> start_only(1, pairs[0].com_next);
  for (int k = 0; k < 10; ++k) start_only[0][k] += 0.001f;
  const AccuracyReport s = summarise(pair_errors({pairs[0]}, start_only));
  EXPECT_NEAR(s.rmse_by_tenth_mm[0], 1.6, 2e-4);
  for (int k = 1; k < kCycleTenths; ++k) EXPECT_EQ(s.rmse_by_tenth_mm[k], 0.0) << k;
  EXPECT_NE(format_report(s, "t").find("RMSE mm by tenth of the cycle: 1.60 0.00 0.00"), std::string::npos)
      << format_report(s, "t");
}

TEST(Metrics, Refusals) {
  std::vector<CyclePair> pairs = {pair(3, 1.0f, 0.0f)};
  std::vector<Curve> pred(1);
  pred[0] = pairs[0].com_next;
  pred[0][7] = NAN;
  try {
    pair_errors(pairs, pred);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "pair_errors: pair 0 (subject 3, cycle 0): prediction point 7 is not finite");
  }
  try {
    pair_errors(pairs, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "pair_errors: 0 predictions for 1 pairs");
  }
}

TEST(Metrics, PairedComparison) {
  auto errs = [](std::vector<double> r) {
    std::vector<PairError> v;
    for (size_t i = 0; i < r.size(); ++i) {
      PairError e;
      e.subject = 1;
      e.cycle = static_cast<int32_t>(i);
      e.rmse_mm = r[i];
      v.push_back(e);
    }
    return v;
  };
  // d = [-1, 0, -2]: A better twice, one tie; mean -1, sd 1, t = -sqrt(3);
  // sign test over 2 untied: p = 2 * 0.25 = 0.5.
  const auto c = compare_paired(errs({1, 2, 3}), errs({2, 2, 5}));
  EXPECT_EQ(c.n, 3u);
  EXPECT_EQ(c.a_better, 2u);
  EXPECT_EQ(c.b_better, 0u);
  EXPECT_EQ(c.ties, 1u);
  EXPECT_NEAR(c.frac_a_better, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(c.mean_diff_mm, -1.0, 1e-12);
  EXPECT_NEAR(c.sd_diff_mm, 1.0, 1e-12);
  EXPECT_NEAR(c.t_stat, -std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(c.sign_test_p, 0.5, 1e-12);
  // 10 of 10 better: p = 2 / 1024.
  std::vector<double> a(10), b(10);
  for (int i = 0; i < 10; ++i) a[i] = 1.0, b[i] = 2.0 + 0.1 * i;
  EXPECT_NEAR(compare_paired(errs(a), errs(b)).sign_test_p, 2.0 / 1024.0, 1e-12);
  auto other = errs({1, 2});
  other[1].cycle = 9;
  EXPECT_THROW(compare_paired(errs({1, 2}), other), Error);
}

}  // namespace
}  // namespace bws::estimation
