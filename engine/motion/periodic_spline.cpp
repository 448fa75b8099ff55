#include "motion/periodic_spline.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>

namespace bws::motion {

void PeriodicCubicSpline::fit(const double* knots_s, const double* values) {
  constexpr std::size_t n = kPoints;
  for (std::size_t i = 0; i <= n; ++i) t_[i] = knots_s[i];
  for (std::size_t i = 0; i < n; ++i) {
    y_[i] = values[i];
    BWS_DEMAND(t_[i + 1] > t_[i]);
  }
  // Continuity of the first derivative at every knot (indices periodic):
  //   h[i-1] M[i-1] + 2 (h[i-1] + h[i]) M[i] + h[i] M[i+1] = rhs[i],
  //   rhs[i] = 6 ((y[i+1] - y[i]) / h[i] - (y[i] - y[i-1]) / h[i-1]).
  // A cyclic tridiagonal system, solved by the Thomas algorithm on the
  // Sherman-Morrison split A = B + u v^T with u = (gamma, 0.., c_last),
  // v = (1, 0.., a_0 / gamma): O(n), on fixed arrays.
  std::array<double, n> h{}, lower{}, diag{}, upper{}, rhs{};
  for (std::size_t i = 0; i < n; ++i) h[i] = t_[i + 1] - t_[i];
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t im = (i + n - 1) % n, ip = (i + 1) % n;
    lower[i] = h[im];
    upper[i] = h[i];
    diag[i] = 2.0 * (h[im] + h[i]);
    rhs[i] = 6.0 * ((y_[ip] - y_[i]) / h[i] - (y_[i] - y_[im]) / h[im]);
  }
  const double bottom_left = upper[n - 1];  // A[n-1][0], from the closing step
  const double top_right = lower[0];   // A[0][n-1]
  const double gamma = -diag[0];
  std::array<double, n> b = diag;
  b[0] -= gamma;
  b[n - 1] -= bottom_left * top_right / gamma;

  // Solves B x = d in place (forward sweep with scratch c').
  std::array<double, n> cp{};
  auto thomas = [&](std::array<double, n>& d) {
    cp[0] = upper[0] / b[0];
    d[0] = d[0] / b[0];
    for (std::size_t i = 1; i < n; ++i) {
      const double denom = b[i] - lower[i] * cp[i - 1];
      cp[i] = i + 1 < n ? upper[i] / denom : 0.0;
      d[i] = (d[i] - lower[i] * d[i - 1]) / denom;
    }
    for (std::size_t i = n - 1; i-- > 0;) d[i] -= cp[i] * d[i + 1];
  };
  std::array<double, n> x = rhs;
  std::array<double, n> z{};
  z[0] = gamma;
  z[n - 1] = bottom_left;
  thomas(x);
  thomas(z);
  const double vx = x[0] + top_right / gamma * x[n - 1];
  const double vz = z[0] + top_right / gamma * z[n - 1];
  const double factor = vx / (1.0 + vz);
  for (std::size_t i = 0; i < n; ++i) m_[i] = x[i] - factor * z[i];
}

SplineSample PeriodicCubicSpline::evaluate(double t_s) const {
  constexpr std::size_t n = kPoints;
  const double period = period_s();
  double phase = std::fmod(t_s - t_[0], period);
  if (phase < 0.0) phase += period;
  const double tau = t_[0] + phase;
  // Interval i with t[i] <= tau < t[i+1].
  const auto it = std::upper_bound(t_.begin(), t_.end(), tau);
  std::size_t i = it == t_.begin() ? 0 : static_cast<std::size_t>(it - t_.begin()) - 1;
  if (i >= n) i = n - 1;
  const std::size_t ip = (i + 1) % n;
  const double h = t_[i + 1] - t_[i];
  const double A = (t_[i + 1] - tau) / h;
  const double B = 1.0 - A;
  SplineSample s;
  s.z = A * y_[i] + B * y_[ip] + ((A * A * A - A) * m_[i] + (B * B * B - B) * m_[ip]) * h * h / 6.0;
  s.v = (y_[ip] - y_[i]) / h - (3.0 * A * A - 1.0) / 6.0 * h * m_[i] + (3.0 * B * B - 1.0) / 6.0 * h * m_[ip];
  s.a = A * m_[i] + B * m_[ip];
  s.jerk = (m_[ip] - m_[i]) / h;
  return s;
}

}  // namespace bws::motion
