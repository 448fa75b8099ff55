#include "motion/harmonic_smoothing.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace bws::motion {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;
constexpr int kMaxKnots = 128;
constexpr int kMaxTerms = 2 * kMaxSmoothingHarmonics + 1;

// Dynamic sizes with fixed maxima: Eigen keeps them on the stack.
using Basis = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxKnots, kMaxTerms>;
using Normal = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxTerms, kMaxTerms>;
using Values = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxKnots, 1>;
using Coefficients = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxTerms, 1>;

}  // namespace

bool smooth_periodic(const double* t, double* z, std::size_t n, double period, int harmonics) {
  if (harmonics < 1 || harmonics > kMaxSmoothingHarmonics || n > static_cast<std::size_t>(kMaxKnots)) return false;
  const int rows = static_cast<int>(n), terms = 2 * harmonics + 1;
  if (rows < terms || !(std::isfinite(period) && period > 0.0)) return false;
  Basis a(rows, terms);
  Values y(rows);
  for (int i = 0; i < rows; ++i) {
    const double phase = kTwoPi * (t[i] - t[0]) / period;
    a(i, 0) = 1.0;
    for (int k = 1; k <= harmonics; ++k) {
      a(i, 2 * k - 1) = std::cos(k * phase);
      a(i, 2 * k) = std::sin(k * phase);
    }
    y(i) = z[i];
  }
  // Normal equations: well conditioned here (near-uniform phases make the
  // columns nearly orthogonal), and LDLT on a fixed-maximum matrix does not
  // allocate, unlike a QR's workspace.
  Normal ata(terms, terms);
  ata.noalias() = a.transpose() * a;
  Coefficients aty(terms);
  aty.noalias() = a.transpose() * y;
  const Eigen::LDLT<Normal> ldlt(ata);
  if (ldlt.info() != Eigen::Success) return false;
  const Coefficients c = ldlt.solve(aty);
  const Values fit = a * c;
  for (int i = 0; i < rows; ++i) {
    if (!std::isfinite(fit(i))) return false;
  }
  for (int i = 0; i < rows; ++i) z[i] = fit(i);
  return true;
}

}  // namespace bws::motion
