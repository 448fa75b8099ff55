// No heap allocation per predict() call, nor per worker submit/poll, checked
// with a counting global operator new (every form: plain, array, nothrow,
// aligned) for this test binary.
#include "core/rng.hpp"
#include "estimation/features.hpp"
#include "estimation/predictor.hpp"
#include "estimation/worker.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

#include "synthetic.hpp"
#include "support/counting_allocator.hpp"


namespace bws::estimation {
namespace {

class PredictAllocation : public ::testing::TestWithParam<bool> {};

// With and without the linear skip path.
TEST_P(PredictAllocation, AllocatesNothing) {
  const Dataset d = test::synthetic_dataset(1, 30, 10);
  const LstmModel m = GetParam() ? test::with_skip(test::random_model(41), d) : test::random_model(41);
  LstmPredictor p(m);
  std::vector<float> x(400), y(100);
  pair_features(d.pairs[0], 0, x.data());
  p.predict(x.data(), y.data());  // warm-up (nothing lazily allocated either, but be fair)
  const long before = g_allocations.load();
  float sum = 0;
  for (size_t k = 0; k < d.pairs.size(); ++k) {
    pair_features(d.pairs[k], k, x.data());
    for (int i = 0; i < 100; ++i) x[static_cast<size_t>(i * 4 + 1)] = 2.5f;  // clamping path too
    p.predict(x.data(), y.data());
    sum += y[50];
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
  auto v = std::make_unique<std::vector<int>>(10);  // the counter works
  EXPECT_GT(g_allocations.load(), before);
}
INSTANTIATE_TEST_SUITE_P(SkipPath, PredictAllocation, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "WithLinearSkip" : "LstmOnly"; });

TEST(Allocation, WorkerSubmitAndPollAllocateNothing) {
  const LstmModel m = test::random_model(41);
  EstimatorWorker w(m);
  Prediction got = w.make_prediction();
  std::vector<float> x(400, 1.0f);
  x[1] = 1.0f;
  // First round trip outside the count: thread start-up, first wait.
  ASSERT_TRUE(w.wait_for(w.submit(x.data(), 0), 10.0, got));
  for (int k = 1; k <= 5; ++k) {
    const long before = g_allocations.load();
    uint64_t seq = 0;
    while ((seq = w.submit(x.data(), k)) == 0) {
    }
    while (!w.poll(got) || got.seq < seq) {
    }
    // Counted on every thread: the submit, the worker's prediction, the poll.
    EXPECT_EQ(g_allocations.load() - before, 0) << "round " << k;
    EXPECT_EQ(got.cycle, k);
  }
}

}  // namespace
}  // namespace bws::estimation
