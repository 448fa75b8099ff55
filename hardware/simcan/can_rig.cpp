#include "hardware/simcan/can_rig.hpp"

#include "core/error.hpp"

#include <cmath>

namespace bws::simcan {

CanRig::CanRig(const session::PlantSetup& setup)
    : hub_(&clock_),
      drive_(hub_, setup),
      master_(hub_, clock_, setup.device, [this] { service(); }) {}

void CanRig::advance(double dt_s) {
  if (!(dt_s > 0.0 && dt_s <= 1e-3))
    throw Error("CAN rig: advance(" + std::to_string(dt_s) + " s) needs 0 < dt <= 1 ms");
  master_.drain_rig_port();
  const int64_t t_us = clock_.now_ns() / 1000;
  drive_.step(t_us, dt_s);
  clock_.advance(std::llround(dt_s * 1e9));
}

void CanRig::inject(const std::string& fault) {
  if (fault == "bus_off") {
    hub_.set_bus_off(true);
    bus_off_ = true;
    return;
  }
  drive_.inject(fault);
}

std::vector<std::string> CanRig::fault_names() const { return can_rig_fault_names(); }

std::unique_ptr<session::PlantLink> make_can_rig(const session::PlantSetup& setup) {
  return std::make_unique<CanRig>(setup);
}

}  // namespace bws::simcan
