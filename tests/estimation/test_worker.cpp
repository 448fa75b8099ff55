// EstimatorWorker: predictions come back in order, equal to a direct
// predict, errors are reported, shutdown is clean.
#include "core/rng.hpp"
#include "estimation/features.hpp"
#include "estimation/worker.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "synthetic.hpp"

namespace bws::estimation {
namespace {

LstmModel worker_model() {
  LstmArchitecture a;
  a.units = 32;
  LstmModel m = test::random_model(31, a, 0.2f);
  m.speed_min_mps = m.speed_max_mps = 0;  // no trained range: the worker tests never clamp
  return m;
}

TEST(Worker, InOrderAndEqualToDirectPredict) {
  const LstmModel m = worker_model();
  const Dataset d = test::synthetic_dataset(2, 5, 9);
  LstmPredictor direct(m);
  EstimatorWorker w(m);
  Prediction got = w.make_prediction();
  std::vector<float> x(400), y(100);
  for (size_t k = 0; k < d.pairs.size(); ++k) {
    pair_features(d.pairs[k], k, x.data());
    uint64_t seq = 0;
    while ((seq = w.submit(x.data(), static_cast<int64_t>(k))) == 0) {
    }
    EXPECT_EQ(seq, k + 1);
    ASSERT_TRUE(w.wait_for(seq, 10.0, got));
    EXPECT_EQ(got.seq, seq);
    EXPECT_EQ(got.cycle, static_cast<int64_t>(k));
    EXPECT_TRUE(got.ok);
    direct.predict(x.data(), y.data());
    EXPECT_EQ(got.com_over_height, y);  // same build, same code path: bit-identical
    EXPECT_FALSE(w.poll(got));          // nothing newer
  }
}

TEST(Worker, ReportsBadInputAndShutsDown) {
  const LstmModel m = worker_model();
  Prediction got;
  {
    EstimatorWorker w(m);
    got = w.make_prediction();
    std::vector<float> x(400, 1.0f);
    x[5 * 4 + 2] = std::nanf("");
    const uint64_t seq = w.submit(x.data(), 7);
    ASSERT_EQ(seq, 1u);
    ASSERT_TRUE(w.wait_for(seq, 10.0, got));
    EXPECT_FALSE(got.ok);
    EXPECT_EQ(got.error, "LstmPredictor features: point 5 hip_flexion_deg is nan");
  }  // destructor joins the worker thread
  // A worker destroyed right after construction also stops cleanly.
  { EstimatorWorker w2(m); }
  SUCCEED();
}

}  // namespace
}  // namespace bws::estimation
