#pragma once
// The engine side of a simulated BWS rig on a CAN bus: the real master
// drivers (CanLiftDrive, CanTreadmillDrive, CanLoadCell), each on its own
// endpoint of a VirtualBus hub, exactly as they would drive the real rig.
// The lift driver owns SYNC (one per control period, after its RPDOs); the
// treadmill's RPDO rides on the next SYNC.
//
// The blocking configure()/activate() of the drivers wait on the rig's
// SimClock and call `service` between polls: the rig lets the simulated nodes
// answer there. After the lift is activated, start-up waits for the drives'
// first feedback, as a live master does before it hands the drives to the
// control loop: one heartbeat period of bus time (serviced each millisecond,
// the physics standing still) so every node's heartbeat has been seen, then
// one SYNC from the rig's own endpoint so the lift's first TPDO carries its
// position -- the loop starts from the position the drive reports, and the
// driver has none before a TPDO.

#include "core/clock.hpp"
#include "core/device_config.hpp"
#include "core/devices.hpp"
#include "hardware/can/virtual_bus.hpp"
#include "hardware/canopen/cia402/lift_drive.hpp"
#include "hardware/canopen/cia402/treadmill_drive.hpp"
#include "hardware/devices/load_cell_can.hpp"

#include <functional>
#include <memory>

namespace bws::simcan {

// devices::LiftDrive over CanLiftDrive whose activate() ends with the drives' first feedback.
class FirstFeedbackLift final : public devices::LiftDrive {
 public:
  FirstFeedbackLift(cia402::CanLiftDrive& drive, std::function<void()> first_feedback)
      : drive_(drive), first_feedback_(std::move(first_feedback)) {}
  std::string name() const override { return drive_.name(); }
  devices::Lifecycle lifecycle() const override { return drive_.lifecycle(); }
  void configure() override { drive_.configure(); }
  void activate() override {
    drive_.activate();
    first_feedback_();
  }
  void deactivate() override { drive_.deactivate(); }
  devices::LiftFeedback read() override { return drive_.read(); }
  void write(const devices::LiftSetpoint& s) override { drive_.write(s); }
  void quick_stop() override { drive_.quick_stop(); }
  void fault_reset() override { drive_.fault_reset(); }

 private:
  cia402::CanLiftDrive& drive_;
  std::function<void()> first_feedback_;
};

class MasterSide {
 public:
  static constexpr uint16_t kHeartbeatTimeMs = 20;  // written to every drive's 0x1017

  // clock: the rig's bus clock (SDO waits, heartbeat timeouts, time stamps); must outlive this.
  // A simulated rig's SimClock, or the wall clock of a live rig (hardware/live).
  // service: lets the simulated nodes handle the bus at the clock's time, or
  // moves a live rig's frames between its hub and the real bus.
  MasterSide(can::VirtualBus::Hub& hub, Clock& clock, const DeviceConfig& device, std::function<void()> service);

  devices::LiftDrive& lift() { return lift_; }
  devices::LoadCell& load_cell() { return cell_; }
  devices::TreadmillDrive& treadmill() { return belt_; }
  cia402::CanLiftDrive& can_lift() { return lift_drive_; }
  cia402::CanTreadmillDrive& can_treadmill() { return belt_; }
  devices::CanLoadCell& can_load_cell() { return cell_; }
  // Drops what the rig's own endpoint received (call once per control period).
  void drain_rig_port();

 private:
  void first_feedback();

  Clock& clock_;
  std::function<void()> service_;
  std::unique_ptr<can::VirtualBus> rig_port_, lift_port_, belt_port_, cell_port_;
  cia402::CanLiftDrive lift_drive_;
  cia402::CanTreadmillDrive belt_;
  devices::CanLoadCell cell_;
  FirstFeedbackLift lift_;
};

}  // namespace bws::simcan
