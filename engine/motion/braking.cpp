#include "motion/braking.hpp"

#include <algorithm>
#include <cmath>

namespace bws::motion {

MotionState integrate(const MotionState& s, double jerk, double duration) {
  const double t = duration;
  MotionState r;
  r.a = s.a + jerk * t;
  r.v = s.v + s.a * t + 0.5 * jerk * t * t;
  r.z = s.z + s.v * t + 0.5 * s.a * t * t + jerk * t * t * t / 6.0;
  return r;
}

double velocity_extent_up(const MotionState& s, double jerk_max) {
  const double ap = std::max(s.a, 0.0);
  return s.v + ap * ap / (2.0 * jerk_max);
}

double velocity_extent_down(const MotionState& s, double jerk_max) {
  const double an = std::max(-s.a, 0.0);
  return s.v - an * an / (2.0 * jerk_max);
}

namespace {
// Velocity once the acceleration has been ramped to zero at the jerk bound;
// its sign is the direction the state still has to be stopped in.
double settled_velocity(const MotionState& s, double jerk_max) {
  return s.v + s.a * std::fabs(s.a) / (2.0 * jerk_max);
}
}  // namespace

RestProfile::RestProfile(const MotionState& start, double accel_max, double jerk_max) : start_(start) {
  const double J = jerk_max;
  const double A = accel_max;
  const double vs = settled_velocity(start, J);
  if (vs == 0.0) {
    // Only the acceleration has to go: one ramp.
    jerk_[0] = start.a > 0.0 ? -J : J;
    t_[0] = std::fabs(start.a) / J;
  } else {
    // Work in the frame where the remaining motion is upward (sigma = +1).
    const double sigma = vs > 0.0 ? 1.0 : -1.0;
    const double v = sigma * start.v;
    const double a = sigma * start.a;
    // Triangular peak: v + a^2/(2J) - ap^2/J = 0 with no hold phase.
    double ap = -std::sqrt(std::max(J * v + 0.5 * a * a, 0.0));
    double hold = 0.0;
    if (ap < -A) {
      ap = -A;
      hold = std::max((v + a * a / (2.0 * J) - A * A / J) / A, 0.0);
    }
    jerk_[0] = -sigma * J;
    t_[0] = std::max((a - ap) / J, 0.0);
    jerk_[1] = 0.0;
    t_[1] = hold;
    jerk_[2] = sigma * J;
    t_[2] = -ap / J;
  }
  MotionState s = start_;
  for (int i = 0; i < 3; ++i) s = integrate(s, jerk_[i], t_[i]);
  // The exact end is rest; rounding is not allowed to leave a creeping velocity.
  end_ = MotionState{s.z, 0.0, 0.0};
}

MotionState RestProfile::sample(double t) const {
  if (t <= 0.0) return start_;
  MotionState s = start_;
  double left = t;
  for (int i = 0; i < 3; ++i) {
    if (left <= t_[i]) return integrate(s, jerk_[i], left);
    s = integrate(s, jerk_[i], t_[i]);
    left -= t_[i];
  }
  return end_;
}

double max_position_when_stopping(const MotionState& s, double accel_max, double jerk_max) {
  // Stopped upward: the top is the end, or the start when the state first
  // still moves down before it comes up to rest.
  if (settled_velocity(s, jerk_max) > 0.0) return std::max(s.z, RestProfile(s, accel_max, jerk_max).end().z);
  // The motion ends downward: the top is where v first crosses zero while the
  // acceleration ramps up at +J (or right now if v <= 0).
  if (s.v <= 0.0) return s.z;
  const double J = jerk_max;
  const double disc = std::max(s.a * s.a - 2.0 * J * s.v, 0.0);
  const double t_top = (-s.a - std::sqrt(disc)) / J;
  return integrate(s, J, std::max(t_top, 0.0)).z;
}

double min_position_when_stopping(const MotionState& s, double accel_max, double jerk_max) {
  const MotionState mirrored{-s.z, -s.v, -s.a};
  return -max_position_when_stopping(mirrored, accel_max, jerk_max);
}

}  // namespace bws::motion
