#pragma once
// devices::TreadmillDrive straight on the simulated plant's belt axis, for runs
// without a CAN bus. Same lifecycle and drive-state rules as SimLiftDrive; the
// speed target is clamped to DeviceConfig::treadmill.speed_max_mps. Fault
// injection: link faults and a drive fault code. read()/write() do not
// allocate or throw.

#include "core/device_config.hpp"
#include "core/devices.hpp"
#include "hardware/sim/link_faults.hpp"
#include "hardware/sim/plant.hpp"

#include <string>

namespace bws::sim {

class SimTreadmillDrive final : public devices::TreadmillDrive {
 public:
  SimTreadmillDrive(Plant& plant, const DeviceConfig& config, std::string name = "sim_treadmill");

  std::string name() const override { return name_; }
  devices::Lifecycle lifecycle() const override { return lifecycle_; }
  void configure() override;
  void activate() override;  // throws bws::Error if unconfigured or the belt will not enable
  void deactivate() override;
  devices::TreadmillFeedback read() override;
  void write(double speed_target_mps) override;
  void fault_reset();  // not in the interface: the CAN drive resets through its controlword

  LinkFaults& link_faults() { return link_; }
  void inject_drive_fault(uint16_t code) { plant_.belt().inject_fault(code); }
  devices::DriveState state() const { return state_; }

 private:
  void update_state();

  Plant& plant_;
  DeviceConfig config_;
  std::string name_;
  devices::Lifecycle lifecycle_ = devices::Lifecycle::Unconfigured;
  devices::DriveState state_ = devices::DriveState::NotReadyToSwitchOn;
  LinkFaults link_;
  devices::TreadmillFeedback last_{};
  uint16_t last_error_ = 0;
};

}  // namespace bws::sim
