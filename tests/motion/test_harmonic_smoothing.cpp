// smooth_periodic: least squares of a truncated Fourier series over one cycle.
#include "motion/harmonic_smoothing.hpp"

#include "core/rng.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace bws::motion {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;

double curve(double phase) {  // a walking CoM cycle's kind: harmonics 2, 4, 6 and a little 1
  return 0.95 + 0.012 * std::cos(2 * phase) + 0.003 * std::sin(4 * phase + 0.4) + 0.0008 * std::cos(6 * phase) +
         0.0004 * std::sin(phase);
}

TEST(HarmonicSmoothing, ASeriesWithinTheHarmonicsIsKeptAtUniformAndUnevenTimes) {
  const double T = 1.1;
  for (const bool uneven : {false, true}) {
    std::array<double, 100> t{}, z{};
    double acc = 0.0;
    for (int i = 0; i < 100; ++i) {
      t[i] = 5.0 + acc;
      acc += T / 100 * (uneven ? (i % 3 == 0 ? 1.3 : 0.85) : 1.0);
    }
    const double period = uneven ? acc : T;
    for (int i = 0; i < 100; ++i) z[i] = curve(kTwoPi * (t[i] - t[0]) / period);
    std::array<double, 100> fit = z;
    ASSERT_TRUE(smooth_periodic(t.data(), fit.data(), 100, period, 8)) << uneven;
    for (int i = 0; i < 100; ++i) EXPECT_NEAR(fit[i], z[i], 1e-12) << i << (uneven ? " uneven" : " uniform");
  }
}

TEST(HarmonicSmoothing, NoiseAboveTheHarmonicsIsRemoved) {
  // White noise of 0.3 mm per point: what stays is its projection on 17 of
  // 100 orthogonal terms, sqrt(17/100) x 0.3 = 0.12 mm RMS expected; the
  // curve itself passes (harmonics <= 6).
  Rng rng(7);
  std::array<double, 100> t{}, z{}, clean{};
  for (int i = 0; i < 100; ++i) {
    t[i] = i * 0.011;
    clean[i] = curve(kTwoPi * i / 100.0);
    z[i] = clean[i] + rng.normal(0.0, 3e-4);
  }
  double before = 0.0, after = 0.0;
  for (int i = 0; i < 100; ++i) before += (z[i] - clean[i]) * (z[i] - clean[i]);
  ASSERT_TRUE(smooth_periodic(t.data(), z.data(), 100, 1.1, 8));
  for (int i = 0; i < 100; ++i) after += (z[i] - clean[i]) * (z[i] - clean[i]);
  before = std::sqrt(before / 100), after = std::sqrt(after / 100);
  EXPECT_NEAR(before, 3e-4, 0.6e-4);
  EXPECT_LT(after, 0.2e-3);
  EXPECT_LT(after, 0.6 * before);
}

TEST(HarmonicSmoothing, ArgumentsItCannotFitLeaveTheValuesAsTheyAre) {
  std::array<double, 100> t{}, z{};
  for (int i = 0; i < 100; ++i) t[i] = i * 0.01, z[i] = (i % 2) ? 1.0 : -1.0;
  const std::array<double, 100> kept = z;
  EXPECT_FALSE(smooth_periodic(t.data(), z.data(), 100, 1.0, 0));
  EXPECT_FALSE(smooth_periodic(t.data(), z.data(), 100, 1.0, kMaxSmoothingHarmonics + 1));
  EXPECT_FALSE(smooth_periodic(t.data(), z.data(), 10, 1.0, 8));  // 17 terms from 10 points
  EXPECT_FALSE(smooth_periodic(t.data(), z.data(), 100, 0.0, 8));
  EXPECT_FALSE(smooth_periodic(t.data(), z.data(), 100, std::nan(""), 8));
  EXPECT_EQ(z, kept);
}

}  // namespace
}  // namespace bws::motion
