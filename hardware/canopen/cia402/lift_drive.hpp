#pragma once
// The lift as a CiA 402 drive in cyclic synchronous position (mode 8), behind
// devices::LiftDrive. Profile position (mode 1) and homing (mode 6) are used
// only by home() and move_to(), which refuse to run with a patient attached.
//
// Per tick: read() drains TPDO1/2, EMCY and heartbeat into LiftFeedback;
// write() sends RPDO1 (controlword + target position) and RPDO2 (velocity
// feed-forward), then SYNC. Position on the wire: 1 increment = 1 um.
// The acceleration feed-forward of LiftSetpoint is not sent (no torque offset
// is mapped); the drive's own servo works from position and velocity.

#include "hardware/canopen/cia402/drive_master.hpp"

namespace bws::cia402 {

class CanLiftDrive final : public devices::LiftDrive {
 public:
  CanLiftDrive(can::Bus& bus, DriveOptions options);

  std::string name() const override { return master_.options().name; }
  devices::Lifecycle lifecycle() const override { return master_.lifecycle(); }
  void configure() override { master_.configure(); }
  void activate() override;
  void deactivate() override { master_.deactivate(); }
  devices::LiftFeedback read() override;
  void write(const devices::LiftSetpoint& setpoint) override;
  void quick_stop() override { master_.request_quick_stop(); }
  void fault_reset() override { master_.request_fault_reset(); }

  // Non-throwing status for the control path (supervisor).
  DriveStatus status() const { return master_.status(); }

  // ---- blocking, never with a patient in the harness ----
  // Homing method 37 (current position is home): the drive reports
  // home_position_m here from now on. Requires activate() first.
  void home(double home_position_m, bool patient_attached);
  // Profile-position move at speed_mps; returns when the drive reports target
  // reached, then switches back to CSP holding the new position.
  void move_to(double position_m, double speed_mps, bool patient_attached, int max_polls = 20000);

 private:
  void require_no_patient(bool patient_attached, const char* what);
  void back_to_csp();

  DriveMaster master_;
  bool homed_ = false;
};

}  // namespace bws::cia402
