#include "hardware/sim/lift_axis.hpp"

#include <algorithm>
#include <cmath>

namespace bws::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
// Enough slots for targets arriving at 10 kHz over the longest allowed delay (50 ms).
constexpr size_t kRingCapacity = 1024;
}  // namespace

LiftAxis::LiftAxis(const LiftParameters& p, double initial_position_m)
    : p_(p),
      wn_(2.0 * kPi * p.servo_bandwidth_hz),
      zeta_(p.servo_damping),
      wi_(p.integral_ratio * 2.0 * kPi * p.servo_bandwidth_hz),
      peak_n_(p.rated_force_n * p.peak_force_ratio),
      delay_ns_(std::llround(p.transport_delay_s * 1e9)),
      ring_(kRingCapacity),
      x_(initial_position_m),
      demand_x_(initial_position_m) {
  reset_targets(x_);
}

void LiftAxis::reset_targets(double x) {
  head_ = 0;
  count_ = 1;
  ring_[0] = Target{t_ns_, x, 0.0};
  demand_x_ = x;
}

void LiftAxis::preload_integrator(double load_n) {
  // The drive releases the brake with the holding force already applied, so the
  // patient does not sag: the integral term starts at the static load.
  const double ki = wi_ * wn_ * wn_ * p_.reflected_mass_kg;
  integral_ = ki > 0.0 ? load_n / ki : 0.0;
}

void LiftAxis::set_enabled(bool on) {
  if (on && fault_ != 0) return;  // a faulted power stage stays off until cleared
  if (on && !enabled_) {
    reset_targets(x_);
    preload_integrator(load_n_);
    saturated_s_ = 0.0;
  }
  if (!on) v_ = 0.0;
  enabled_ = on;
}

void LiftAxis::set_target(double position_m, double velocity_ff_mps) {
  if (!std::isfinite(position_m) || !std::isfinite(velocity_ff_mps)) return;  // a drive ignores garbage
  Target& newest = ring_[head_];
  if (count_ > 0 && newest.t_ns == t_ns_) {  // a second target in the same instant replaces the first
    newest.x = position_m;
    newest.v = velocity_ff_mps;
    return;
  }
  head_ = (head_ + 1) % ring_.size();
  ring_[head_] = Target{t_ns_, position_m, velocity_ff_mps};
  count_ = std::min(count_ + 1, ring_.size());
}

void LiftAxis::delayed_target(int64_t t_ns, double& x, double& v) const {
  const int64_t t_eff = t_ns - delay_ns_;
  // Walk back from the newest target to the last one at or before t_eff.
  size_t i = head_;
  for (size_t n = 0; n + 1 < count_ && ring_[i].t_ns > t_eff; ++n) i = (i + ring_.size() - 1) % ring_.size();
  const Target& a = ring_[i];
  if (i == head_ || a.t_ns > t_eff) {  // nothing newer yet, or all targets are younger: hold
    x = a.x;
    v = a.v;
    return;
  }
  const Target& b = ring_[(i + 1) % ring_.size()];
  const double s = static_cast<double>(t_eff - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  x = a.x + s * (b.x - a.x);
  v = a.v + s * (b.v - a.v);
}

void LiftAxis::hold_load(int64_t t_ns, double harness_force_n) {
  t_ns_ = t_ns;
  load_n_ = harness_force_n;
  if (!enabled_) reset_targets(x_);
}

void LiftAxis::trip(uint16_t code) {
  fault_ = code;
  enabled_ = false;  // power stage off: the brake holds
  v_ = 0.0;
  motor_force_n_ = 0.0;
}

void LiftAxis::inject_fault(uint16_t code) {
  injected_ = code;
  if (code != 0) trip(code);
}

void LiftAxis::clear_fault() {
  if (injected_ != 0) return;
  fault_ = 0;
}

double LiftAxis::position_m() const {
  const double q = p_.encoder_resolution_m;
  return q > 0.0 ? std::round(x_ / q) * q : x_;
}

void LiftAxis::substep(int64_t t_ns, double h_s, double harness_force_n) {
  t_ns_ = t_ns;
  load_n_ = harness_force_n;
  if (!enabled_) {  // brake: the carriage does not move, whatever the load
    reset_targets(x_);
    motor_force_n_ = 0.0;
    return;
  }
  double xd = 0.0, vd = 0.0;
  delayed_target(t_ns, xd, vd);
  demand_x_ = xd;
  const double e = xd - x_;
  if (std::fabs(e) > p_.following_error_max_m) {
    trip(kFaultFollowingError);
    return;
  }
  integral_ += e * h_s;
  // The drive's servo, tuned to the reflected mass: PID on position with velocity feed-forward.
  const double accel_cmd = wn_ * wn_ * e + 2.0 * zeta_ * wn_ * (vd - v_) + wi_ * wn_ * wn_ * integral_;
  const double f_cmd = p_.reflected_mass_kg * accel_cmd;
  motor_force_n_ = std::clamp(f_cmd, -peak_n_, peak_n_);
  saturated_s_ = std::fabs(f_cmd) >= peak_n_ ? saturated_s_ + h_s : 0.0;
  if (saturated_s_ >= p_.over_current_s) {
    trip(kFaultOverCurrent);
    return;
  }
  const double friction =
      p_.viscous_n_per_mps * v_ + p_.coulomb_n * std::tanh(v_ / p_.coulomb_smoothing_mps);
  const double a = (motor_force_n_ - harness_force_n - friction) / p_.reflected_mass_kg;
  v_ += a * h_s;  // semi-implicit Euler
  x_ += v_ * h_s;
}

}  // namespace bws::sim
