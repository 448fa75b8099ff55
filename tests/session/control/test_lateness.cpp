#include "session/control/lateness.hpp"

#include <gtest/gtest.h>

namespace bws::control {
namespace {

TEST(LatenessHistogram, QuantilesOfAKnownDistribution) {
  LatenessHistogram h;
  for (int i = 1; i <= 1000; ++i) h.add(i * 1000LL);  // 1..1000 µs
  EXPECT_EQ(h.count(), 1000);
  EXPECT_NEAR(h.quantile_us(0.5), 500.0, 1.0);    // bin edges are 1 µs
  EXPECT_NEAR(h.quantile_us(0.99), 990.0, 1.0);
  EXPECT_NEAR(h.quantile_us(0.999), 999.0, 1.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 1000.0);
}

TEST(LatenessHistogram, OverflowAndNegativeAndReset) {
  LatenessHistogram h;
  h.add(-5);              // early wake-ups count as on time
  h.add(50'000'000);      // 50 ms: past the last bin, still the exact max
  EXPECT_DOUBLE_EQ(h.quantile_us(0.0), 1.0);
  EXPECT_DOUBLE_EQ(h.quantile_us(1.0), 50000.0);
  h.reset();
  EXPECT_EQ(h.count(), 0);
  EXPECT_DOUBLE_EQ(h.quantile_us(0.5), 0.0);
}

}  // namespace
}  // namespace bws::control
