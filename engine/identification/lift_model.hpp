#pragma once
// The grey-box lift model identification fits, and its simulation (templated so
// Ceres can differentiate it). The structure is the drive's documented servo:
// a PID position loop with velocity feed-forward, tuned to the reflected mass,
// acting on a target delayed by the transport delay and interpolated linearly
// in time, with the measured harness force as the load (docs/identification.md):
//
//   e   = u(t - tau) - y,   I' = e
//   y'' = wn^2 e + 2 zeta wn (u'(t - tau) - y') + rho wn^3 I
//         - alpha (F(t) - F(0)) - beta y' - gamma tanh(y' / v_s)
//
// wn = 2 pi bandwidth, rho = integral corner / wn, alpha = 1 / reflected mass,
// beta = viscous friction / mass, gamma = Coulomb friction / mass.

#include "identification/response_record.hpp"

#include <ceres/jet.h>

#include <cmath>
#include <vector>

namespace bws::identification {

// Parameter layout of the lift model in the Ceres parameter block.
enum LiftParam : int { kDelay = 0, kBandwidth, kDamping, kIntegralRatio, kLoadPerKg, kViscous, kCoulomb, kNumLiftParams };

struct LiftModel {
  double delay_s = 0.0;          // transport delay tau [s]
  double bandwidth_hz = 0.0;     // servo natural frequency wn / 2 pi [Hz]
  double damping = 0.0;          // zeta [1]
  double integral_ratio = 0.0;   // rho [1]
  double load_per_kg = 0.0;      // alpha = 1 / reflected mass [1/kg]
  double viscous_per_s = 0.0;    // beta [1/s]
  double coulomb_mps2 = 0.0;     // gamma [m/s^2]
};

inline constexpr double kCoulombSmoothingMps = 1e-3;  // v_s, the regularised Coulomb law's width [m/s]

namespace detail {
inline double scalar(double x) { return x; }
template <typename T, int N>
double scalar(const ceres::Jet<T, N>& x) { return x.a; }

// Linear interpolation of a uniformly sampled series at time t (held outside the record).
template <typename T>
T interpolate(const std::vector<double>& v, double t0, double dt, const T& t) {
  const T x = (t - t0) / dt;
  const double xs = scalar(x);
  if (xs <= 0.0) return T(v.front());
  const size_t last = v.size() - 1;
  if (xs >= static_cast<double>(last)) return T(v.back());
  const size_t k = static_cast<size_t>(xs);
  const T frac = x - static_cast<double>(k);
  return T(v[k]) + frac * (v[k + 1] - v[k]);
}
}  // namespace detail

// Simulates the model over the record (substeps semi-implicit Euler steps per
// sample) and writes the model position at every sample into y_out[0..n).
template <typename T>
void simulate_lift(const ResponseRecord& r, const T* p, int substeps, double force_at_rest_n, T* y_out) {
  const double t0 = r.t_s.front();
  const double dt = r.dt_s();
  const double h = dt / substeps;
  using std::tanh;
  const T wn = 2.0 * 3.14159265358979323846 * p[kBandwidth];
  const T wn2 = wn * wn;
  const T two_zeta_wn = 2.0 * p[kDamping] * wn;
  const T ki = p[kIntegralRatio] * wn2 * wn;
  T y = T(r.measured_position_m.front());
  T v = T(0.0);
  T integral = T(0.0);
  y_out[0] = y;
  for (size_t i = 0; i + 1 < r.t_s.size(); ++i) {
    for (int j = 1; j <= substeps; ++j) {
      const double t = r.t_s[i] + j * h;
      const T t_delayed = T(t) - p[kDelay];
      const T ud = detail::interpolate(r.commanded_position_m, t0, dt, t_delayed);
      const T vd = detail::interpolate(r.commanded_velocity_mps, t0, dt, t_delayed);
      const double load = detail::interpolate(r.measured_force_n, t0, dt, t) - force_at_rest_n;
      const T e = ud - y;
      integral += e * h;
      const T a = wn2 * e + two_zeta_wn * (vd - v) + ki * integral - p[kLoadPerKg] * load - p[kViscous] * v -
                  p[kCoulomb] * tanh(v / kCoulombSmoothingMps);
      v += a * h;
      y += v * h;
    }
    y_out[i + 1] = y;
  }
}

}  // namespace bws::identification
