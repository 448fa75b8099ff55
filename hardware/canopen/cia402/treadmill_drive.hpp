#pragma once
// The treadmill belt as a CiA 402 drive in cyclic synchronous velocity
// (mode 9), behind devices::TreadmillDrive. Per tick: read() drains TPDO1/2,
// EMCY and heartbeat; write() sends RPDO1 (controlword + target velocity
// 0x60FF, 1 increment = 1 um/s) and then SYNC (if this driver produces it).

#include "hardware/canopen/cia402/drive_master.hpp"

namespace bws::cia402 {

class CanTreadmillDrive final : public devices::TreadmillDrive {
 public:
  CanTreadmillDrive(can::Bus& bus, DriveOptions options);

  std::string name() const override { return master_.options().name; }
  devices::Lifecycle lifecycle() const override { return master_.lifecycle(); }
  void configure() override { master_.configure(); }
  void activate() override { master_.activate(); }
  void deactivate() override { master_.deactivate(); }
  devices::TreadmillFeedback read() override;
  void write(double speed_target_mps) override;
  void quick_stop() { master_.request_quick_stop(); }
  void fault_reset() { master_.request_fault_reset(); }
  DriveStatus status() const { return master_.status(); }

 private:
  DriveMaster master_;
};

}  // namespace bws::cia402
