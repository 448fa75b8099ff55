// smooth_cycle: one cycle's 100 knots truncated to their first harmonics.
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

// 101 knot times over a period starting at 5 s: even, or with every third
// step 30 % longer and the others 15 % shorter.
std::array<double, 101> knot_times(double period, bool uneven) {
  std::array<double, 101> t{};
  double acc = 0.0;
  for (int i = 0; i < 100; ++i) acc += uneven ? (i % 3 == 0 ? 1.3 : 0.85) : 1.0;
  double at = 5.0;
  for (int i = 0; i <= 100; ++i) {
    t[i] = at;
    if (i < 100) at += period / acc * (uneven ? (i % 3 == 0 ? 1.3 : 0.85) : 1.0);
  }
  t[100] = 5.0 + period;
  return t;
}

TEST(HarmonicSmoothing, ACycleWithinTheHarmonicsIsKeptAtEvenAndUnevenSteps) {
  // Even steps: the discrete Fourier series reproduces it to rounding. Uneven
  // ones go through the spline's resampling: its O(h^4) error, ~1e-7 m here.
  const double T = 1.1;
  for (const bool uneven : {false, true}) {
    const std::array<double, 101> t = knot_times(T, uneven);
    std::array<double, 100> z{};
    for (int i = 0; i < 100; ++i) z[i] = curve(kTwoPi * (t[i] - t[0]) / T);
    std::array<double, 100> fit = z;
    ASSERT_TRUE(smooth_cycle(t.data(), fit.data(), 8)) << uneven;
    double worst = 0.0;
    for (int i = 0; i < 100; ++i) worst = std::max(worst, std::fabs(fit[i] - z[i]));
    EXPECT_LT(worst, uneven ? 1e-6 : 1e-12) << (uneven ? "uneven" : "even");
  }
}

TEST(HarmonicSmoothing, NoiseAboveTheHarmonicsIsRemoved) {
  // White noise of 0.3 mm per point: what stays is its projection on 17 of
  // 100 orthogonal terms, sqrt(17/100) x 0.3 = 0.12 mm RMS expected; the
  // curve itself passes (harmonics <= 6).
  Rng rng(7);
  const std::array<double, 101> t = knot_times(1.1, false);
  std::array<double, 100> z{}, clean{};
  for (int i = 0; i < 100; ++i) {
    clean[i] = curve(kTwoPi * i / 100.0);
    z[i] = clean[i] + rng.normal(0.0, 3e-4);
  }
  double before = 0.0, after = 0.0;
  for (int i = 0; i < 100; ++i) before += (z[i] - clean[i]) * (z[i] - clean[i]);
  ASSERT_TRUE(smooth_cycle(t.data(), z.data(), 8));
  for (int i = 0; i < 100; ++i) after += (z[i] - clean[i]) * (z[i] - clean[i]);
  before = std::sqrt(before / 100), after = std::sqrt(after / 100);
  EXPECT_NEAR(before, 3e-4, 0.6e-4);
  EXPECT_LT(after, 0.2e-3);
  EXPECT_LT(after, 0.6 * before);
}

TEST(HarmonicSmoothing, ArgumentsItCannotUseLeaveTheValuesAsTheyAre) {
  std::array<double, 101> t = knot_times(1.0, false);
  std::array<double, 100> z{};
  for (int i = 0; i < 100; ++i) z[i] = (i % 2) ? 1.0 : -1.0;
  const std::array<double, 100> kept = z;
  EXPECT_FALSE(smooth_cycle(t.data(), z.data(), 0));
  EXPECT_FALSE(smooth_cycle(t.data(), z.data(), kMaxSmoothingHarmonics + 1));
  t[40] = t[39];  // not strictly increasing
  EXPECT_FALSE(smooth_cycle(t.data(), z.data(), 8));
  t = knot_times(1.0, false);
  t[100] = std::nan("");
  EXPECT_FALSE(smooth_cycle(t.data(), z.data(), 8));
  EXPECT_EQ(z, kept);
}

}  // namespace
}  // namespace bws::motion
