#include "hardware/sim/belt_axis.hpp"

#include <algorithm>
#include <cmath>

namespace bws::sim {

void BeltAxis::set_enabled(bool on) {
  if (on && fault_ != 0) return;
  enabled_ = on;
  if (!on) target_ = 0.0;
}

void BeltAxis::set_target_velocity(double speed_mps) {
  over_speed_ = !std::isfinite(speed_mps) || std::fabs(speed_mps) > p_.speed_max_mps;
  if (over_speed_) {
    trip(kFaultBeltSpeed);
    return;
  }
  target_ = speed_mps;
}

void BeltAxis::trip(uint16_t code) {
  fault_ = code;
  enabled_ = false;
  target_ = 0.0;
}

void BeltAxis::inject_fault(uint16_t code) {
  injected_ = code;
  if (code != 0) trip(code);
}

void BeltAxis::clear_fault() {
  if (injected_ != 0 || over_speed_) return;
  fault_ = 0;
}

void BeltAxis::substep(double h_s) {
  const double goal = enabled_ ? target_ : 0.0;
  const double a = std::clamp((goal - v_) / p_.time_constant_s, -p_.accel_max_mps2, p_.accel_max_mps2);
  const double next = v_ + a * h_s;
  // Do not overshoot the goal within one sub-step.
  v_ = (goal - v_) * (goal - next) <= 0.0 ? goal : next;
}

}  // namespace bws::sim
