#pragma once
// devices::LiftDrive straight on the simulated plant's lift axis, for runs
// without a CAN bus. Lifecycle: configure -> activate (operation enabled, CSP)
// -> deactivate (brake). The drive state follows the axis: Fault when the axis
// faults; QuickStopActive after quick_stop(), decelerating at
// LiftParameters::quick_stop_decel_mps2 and then holding. Setpoints are clamped
// to DeviceConfig::lift's position range (the drive's software limits).
// Fault injection: link faults (stale, dropouts, heartbeat loss) and a drive
// fault code. read()/write()/quick_stop()/fault_reset() do not allocate or throw.

#include "core/device_config.hpp"
#include "core/devices.hpp"
#include "hardware/sim/link_faults.hpp"
#include "hardware/sim/plant.hpp"

#include <string>

namespace bws::sim {

class SimLiftDrive final : public devices::LiftDrive {
 public:
  SimLiftDrive(Plant& plant, const DeviceConfig& config, std::string name = "sim_lift");

  std::string name() const override { return name_; }
  devices::Lifecycle lifecycle() const override { return lifecycle_; }
  void configure() override;
  void activate() override;  // throws bws::Error if unconfigured or the axis will not enable
  void deactivate() override;
  devices::LiftFeedback read() override;
  void write(const devices::LiftSetpoint& setpoint) override;
  void quick_stop() override;
  void fault_reset() override;

  LinkFaults& link_faults() { return link_; }
  void inject_drive_fault(uint16_t code) { plant_.lift().inject_fault(code); }  // 0 withdraws it
  devices::DriveState state() const { return state_; }

 private:
  void update_state();
  void command_quick_stop_ramp();

  Plant& plant_;
  DeviceConfig config_;
  std::string name_;
  devices::Lifecycle lifecycle_ = devices::Lifecycle::Unconfigured;
  devices::DriveState state_ = devices::DriveState::NotReadyToSwitchOn;
  LinkFaults link_;
  devices::LiftFeedback last_{};
  uint16_t last_error_ = 0;
  // Quick-stop ramp: from x0 at v0 (time t0), decelerating to rest.
  double qs_x0_ = 0.0, qs_v0_ = 0.0;
  int64_t qs_t0_ns_ = 0;
};

}  // namespace bws::sim
