#pragma once
// Smoothing of one predicted CoM cycle before it becomes a lift trajectory
// (docs/motion.md, "Harmonic smoothing").
//
// The LSTM's 100 heights carry point-to-point noise of a few tenths of a mm.
// A spline through them passes that noise on as acceleration and jerk: on the
// reference plant the jerk of a raw predicted cycle peaks at 300-700 m/s^3,
// past the lift's 300 m/s^3, so the envelope clipped 10-19 % of VCHA ticks and
// the lift lagged its own trajectory by about 40 ms. A walking CoM cycle is a
// smooth periodic curve: its first harmonics (2 per step) carry it, and
// truncating to 8 harmonics moved the prediction's error against the walker's
// true CoM from 2.72 to 2.71 mm RMS while the peak jerk fell to ~90 m/s^3.
//
// The fit is least squares of a Fourier series of `harmonics` terms over one
// period at the knots' phases, so non-uniform time steps are handled; the
// values are replaced by the series at the same knots. Fixed-size storage:
// no allocation (the control thread calls it).

#include <cstddef>

namespace bws::motion {

inline constexpr int kMaxSmoothingHarmonics = 24;

// t[0..n-1]: knot times within one period [t[0], t[0] + period); z: values,
// replaced by the fit. harmonics in [1, kMaxSmoothingHarmonics] and
// 2 * harmonics + 1 <= n; otherwise z is left as it is and false is returned.
bool smooth_periodic(const double* t, double* z, std::size_t n, double period, int harmonics);

}  // namespace bws::motion
