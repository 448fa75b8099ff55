#pragma once
// Smoothing of one predicted CoM cycle before it becomes a lift trajectory
// (docs/motion.md, "Harmonic smoothing").
//
// The LSTM's 100 heights carry point-to-point noise of a few tenths of a mm.
// A spline through them passes that noise on as acceleration and jerk: on the
// reference plant the jerk of a raw predicted cycle peaks at 300-700 m/s^3,
// past the lift's 300 m/s^3, so the envelope clipped 10-19 % of VCHA ticks.
// A walking CoM cycle is a smooth periodic curve: its first harmonics (2 per
// step) carry it, and truncating to 8 harmonics moved the prediction's error
// against the walker's true CoM from 2.72 to 2.71 mm RMS while the peak jerk
// fell to ~90 m/s^3.
//
// How: the cycle is resampled at 100 even phases by the periodic spline
// through its knots (exact for the even steps the estimator makes; for
// uneven ones the spline's O(h^4) interpolation error), truncated there to
// its first `harmonics` harmonics (the discrete Fourier series, for even
// samples exactly the least-squares fit), and the series replaces the values
// at the knots' own times. Fixed-size storage: no allocation (the control
// thread calls it).
//
// Plain sums: simpler than a least-squares solve for even samples. (A first
// version with an Eigen solve exposed estimation/network.cpp's AVX2 kernels
// leaking into other files under Eigen's names; fixed there, docs/estimation.md.)

#include <cstddef>

namespace bws::motion {

inline constexpr int kMaxSmoothingHarmonics = 24;

// knots_s: 101 strictly increasing times, the last closing the period;
// values: the 100 positions, replaced by the smoothed ones. harmonics in
// [1, kMaxSmoothingHarmonics]; otherwise the values are left as they are and
// false is returned.
bool smooth_cycle(const double* knots_s, double* values, int harmonics);

}  // namespace bws::motion
