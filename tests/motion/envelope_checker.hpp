#pragma once
// Test helper: checks one commanded lift state against the hard limits of a
// DeviceConfig and against the previous one (jerk, and that the position is
// the exact integral of the applied jerk), counting violations.
#include "core/device_config.hpp"
#include "motion/braking.hpp"

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

namespace bws::motion::test {

class LimitChecker {
 public:
  LimitChecker(const LiftLimits& limits, double dt) : lim_(limits), dt_(dt) {}

  void start(const MotionState& s) {
    prev_ = s;
    have_prev_ = true;
  }

  // Returns true when the state is inside every limit (relative tolerance 1e-9).
  bool check(const MotionState& s, double jerk) {
    ++ticks_;
    bool ok = true;
    const double tz = kRel * std::max(std::fabs(lim_.position_max_m), 1.0);
    if (!(s.z <= lim_.position_max_m + tz && s.z >= lim_.position_min_m - tz)) ok = record("position", s.z);
    if (!(std::fabs(s.v) <= lim_.speed_max_mps * (1 + kRel))) ok = record("speed", s.v);
    if (!(std::fabs(s.a) <= lim_.accel_max_mps2 * (1 + kRel))) ok = record("accel", s.a);
    if (have_prev_) {
      const double j = (s.a - prev_.a) / dt_;
      if (!(std::fabs(j) <= lim_.jerk_max_mps3 * (1 + kRel) + 1e-6)) ok = record("jerk", j);
      // Consistency: what the drive gets is the integral of the jerk (no teleporting).
      const MotionState expect = integrate(prev_, jerk, dt_);
      if (!(std::fabs(expect.z - s.z) <= 1e-12 && std::fabs(expect.v - s.v) <= 1e-12)) ok = record("consistency", s.z - expect.z);
    }
    prev_ = s;
    have_prev_ = true;
    return ok;
  }

  uint64_t violations() const { return violations_; }
  uint64_t ticks() const { return ticks_; }
  const std::string& first() const { return first_; }

 private:
  static constexpr double kRel = 1e-9;
  bool record(const char* what, double value) {
    if (violations_++ == 0) {
      std::ostringstream o;
      o << what << " = " << value << " at tick " << ticks_;
      first_ = o.str();
    }
    return false;
  }
  LiftLimits lim_;
  double dt_;
  MotionState prev_;
  bool have_prev_ = false;
  uint64_t violations_ = 0;
  uint64_t ticks_ = 0;
  std::string first_;
};

}  // namespace bws::motion::test
