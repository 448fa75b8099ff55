#include "motion/harmonic_smoothing.hpp"

#include "motion/periodic_spline.hpp"

#include <array>
#include <cmath>

namespace bws::motion {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;
constexpr std::size_t kN = PeriodicCubicSpline::kPoints;

}  // namespace

bool smooth_cycle(const double* knots_s, double* values, int harmonics) {
  if (harmonics < 1 || harmonics > kMaxSmoothingHarmonics) return false;
  static_assert(2 * kMaxSmoothingHarmonics + 1 <= static_cast<int>(kN), "the series fits in the samples");
  const double t0 = knots_s[0], period = knots_s[kN] - knots_s[0];
  if (!(std::isfinite(period) && period > 0.0)) return false;
  for (std::size_t i = 0; i < kN; ++i)
    if (!(knots_s[i + 1] > knots_s[i])) return false;

  PeriodicCubicSpline through_knots;
  through_knots.fit(knots_s, values);
  std::array<double, kN> even{};
  for (std::size_t j = 0; j < kN; ++j) even[j] = through_knots.evaluate(t0 + period * j / kN).z;

  // Discrete Fourier coefficients of the even samples, up to `harmonics`.
  std::array<double, kMaxSmoothingHarmonics + 1> a{}, b{};
  for (std::size_t j = 0; j < kN; ++j) a[0] += even[j];
  a[0] /= kN;
  for (int k = 1; k <= harmonics; ++k) {
    for (std::size_t j = 0; j < kN; ++j) {
      const double phase = kTwoPi * k * static_cast<double>(j) / kN;
      a[k] += even[j] * std::cos(phase);
      b[k] += even[j] * std::sin(phase);
    }
    a[k] *= 2.0 / kN;
    b[k] *= 2.0 / kN;
  }

  std::array<double, kN> smoothed{};
  for (std::size_t i = 0; i < kN; ++i) {
    const double phase = kTwoPi * (knots_s[i] - t0) / period;
    double v = a[0];
    for (int k = 1; k <= harmonics; ++k) v += a[k] * std::cos(k * phase) + b[k] * std::sin(k * phase);
    if (!std::isfinite(v)) return false;
    smoothed[i] = v;
  }
  for (std::size_t i = 0; i < kN; ++i) values[i] = smoothed[i];
  return true;
}

}  // namespace bws::motion
