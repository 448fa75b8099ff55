#pragma once
// TEST-ONLY stand-ins for the simulated plant (the real one is hardware/sim):
// a first-order position servo with a speed limit, enough to close the CSP
// loop, and a belt that ramps to its target speed.

#include "hardware/sim/axis.hpp"

#include <algorithm>
#include <cstdint>

namespace bws::testing {

class ServoAxis final : public sim::PositionAxis {
 public:
  explicit ServoAxis(double position_m = 1.0, double tau_s = 0.01, double vmax_mps = 1.0)
      : pos_(position_m), tau_(tau_s), vmax_(vmax_mps) {}
  void set_enabled(bool on) override { enabled_ = on && fault_ == 0; }
  bool enabled() const override { return enabled_; }
  void set_target(double p, double v_ff) override { target_ = p; ff_ = v_ff; }
  double position_m() const override { return pos_; }
  double velocity_mps() const override { return vel_; }
  uint16_t fault_code() const override { return fault_; }
  void clear_fault() override { if (!fault_persists) fault_ = 0; }
  void step(double dt) {
    if (fault_) enabled_ = false;
    vel_ = enabled_ ? std::clamp((target_ - pos_) / tau_ + ff_, -vmax_, vmax_) : 0.0;
    pos_ += vel_ * dt;
  }
  void raise_fault(uint16_t code) { fault_ = code; }
  bool fault_persists = false;
  double target() const { return target_; }

 private:
  double pos_, tau_, vmax_;
  double target_ = 0.0, ff_ = 0.0, vel_ = 0.0;
  bool enabled_ = false;
  uint16_t fault_ = 0;
};

class BeltAxis final : public sim::VelocityAxis {
 public:
  void set_enabled(bool on) override { enabled_ = on; }
  bool enabled() const override { return enabled_; }
  void set_target_velocity(double v) override { target_ = v; }
  double velocity_mps() const override { return vel_; }
  uint16_t fault_code() const override { return 0; }
  void clear_fault() override {}
  // Ramps at 0.5 m/s^2 towards the target (or 0 when disabled).
  void step(double dt) {
    const double goal = enabled_ ? target_ : 0.0;
    vel_ += std::clamp(goal - vel_, -0.5 * dt, 0.5 * dt);
  }

 private:
  bool enabled_ = false;
  double target_ = 0.0, vel_ = 0.0;
};

}  // namespace bws::testing
