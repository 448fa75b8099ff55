#pragma once
// Periodic C2 cubic spline through the 100 set-points of one predicted gait
// cycle. The cycle is treated as one period: point 100 is point 0 of the
// repeated cycle, one closing step after point 99, so the spline is C2
// everywhere including the wrap, and evaluating past the cycle end repeats
// the cycle shape (the extrapolation when the next prediction is late).
//
// Storage is fixed-size: fitting and evaluating never allocate.

#include <array>
#include <cstddef>

namespace bws::motion {

struct SplineSample {
  double z = 0.0;     // position [m]
  double v = 0.0;     // first derivative [m/s]
  double a = 0.0;     // second derivative [m/s^2]
  double jerk = 0.0;  // third derivative, piecewise constant [m/s^3]
};

class PeriodicCubicSpline {
 public:
  static constexpr std::size_t kPoints = 100;

  // knots_s: kPoints + 1 strictly increasing times (the last closes the
  // period); values: kPoints positions. Preconditions checked with BWS_DEMAND.
  void fit(const double* knots_s, const double* values);

  SplineSample evaluate(double t_s) const;  // any t: wrapped into the period
  void shift(double delta) {                // adds a constant (C2 unchanged)
    for (double& y : y_) y += delta;
  }

  double start_s() const { return t_[0]; }
  double period_s() const { return t_[kPoints] - t_[0]; }
  double knot(std::size_t i) const { return t_[i]; }
  double value(std::size_t i) const { return y_[i]; }

 private:
  std::array<double, kPoints + 1> t_{};
  std::array<double, kPoints> y_{};
  std::array<double, kPoints> m_{};  // second derivatives at the knots
};

}  // namespace bws::motion
