#pragma once
// Jerk-limited kinematics of one axis (the lift): exact integration of a
// piecewise-constant jerk, and the time-optimal profile that brings a moving
// state to rest under an acceleration and a jerk bound. The safety envelope
// uses it to know, before it commands a state, how far the lift would travel
// if it had to stop from there; the controller's hold and quick-stop modes
// follow it directly.
//
// Units: m, m/s, m/s^2, m/s^3. Pure functions, no allocation, no exceptions.

namespace bws::motion {

struct MotionState {
  double z = 0.0;  // position [m]
  double v = 0.0;  // velocity [m/s]
  double a = 0.0;  // acceleration [m/s^2]
};

// State after holding `jerk` constant for `duration` (exact).
MotionState integrate(const MotionState& s, double jerk, double duration);

// Velocity the state reaches when its acceleration is brought to zero as fast
// as the jerk bound allows: the highest (resp. lowest) velocity any stopping
// manoeuvre must pass through.
double velocity_extent_up(const MotionState& s, double jerk_max);
double velocity_extent_down(const MotionState& s, double jerk_max);

// Time-optimal bang-zero-bang jerk profile from s to rest (v = 0, a = 0) with
// |a| <= accel_max, |j| <= jerk_max: jerk -J until the acceleration reaches the
// peak braking value, hold it, jerk +J back to zero exactly when v reaches 0
// (mirrored when the state moves down).
class RestProfile {
 public:
  RestProfile() = default;
  RestProfile(const MotionState& start, double accel_max, double jerk_max);

  MotionState sample(double t) const;  // t since the start [s]; at rest after duration()
  double duration() const { return t_[0] + t_[1] + t_[2]; }
  const MotionState& end() const { return end_; }

 private:
  MotionState start_;
  double jerk_[3] = {0.0, 0.0, 0.0};
  double t_[3] = {0.0, 0.0, 0.0};
  MotionState end_;
};

// Highest / lowest position reached while stopping time-optimally from s.
double max_position_when_stopping(const MotionState& s, double accel_max, double jerk_max);
double min_position_when_stopping(const MotionState& s, double accel_max, double jerk_max);

}  // namespace bws::motion
