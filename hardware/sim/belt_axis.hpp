#pragma once
// The simulated treadmill belt behind sim::VelocityAxis: first-order speed
// response to the target, bounded by the drive's acceleration limit. Disabled
// or faulted, the belt is braked to a stop at that limit (a belt under a
// patient never stops dead). No allocation.

#include "hardware/sim/axis.hpp"
#include "hardware/sim/plant_parameters.hpp"

#include <cstdint>

namespace bws::sim {

inline constexpr uint16_t kFaultBeltSpeed = 0x8400;  // CiA 402: velocity/speed controller

class BeltAxis final : public VelocityAxis {
 public:
  explicit BeltAxis(const BeltParameters& p) : p_(p) {}

  void set_enabled(bool on) override;
  bool enabled() const override { return enabled_; }
  void set_target_velocity(double speed_mps) override;
  double velocity_mps() const override { return v_; }
  uint16_t fault_code() const override { return fault_; }
  void clear_fault() override;

  void substep(double h_s);
  void inject_fault(uint16_t code);  // nonzero: faults now and blocks clear_fault() until withdrawn
  double target_mps() const { return target_; }

 private:
  void trip(uint16_t code);

  BeltParameters p_;
  double v_ = 0.0;
  double target_ = 0.0;
  bool enabled_ = false;
  bool over_speed_ = false;  // the cause of kFaultBeltSpeed is still present
  uint16_t fault_ = 0;
  uint16_t injected_ = 0;
};

}  // namespace bws::sim
