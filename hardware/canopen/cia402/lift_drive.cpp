#include "hardware/canopen/cia402/lift_drive.hpp"

#include "core/error.hpp"

#include <cmath>
#include <utility>

namespace bws::cia402 {

CanLiftDrive::CanLiftDrive(can::Bus& bus, DriveOptions options)
    : master_(bus, std::move(options), Mode::CyclicSynchronousPosition) {}

void CanLiftDrive::activate() {
  master_.set_mode(Mode::CyclicSynchronousPosition);
  master_.activate();
}

devices::LiftFeedback CanLiftDrive::read() {
  devices::LiftFeedback fb;
  fb.fresh = master_.poll();
  const DriveStatus s = master_.status();
  fb.t_us = s.last_tpdo_us;
  fb.position_m = to_metres(s.position_inc);
  fb.velocity_mps = to_metres(s.velocity_inc);
  fb.state = s.state;
  fb.statusword = s.statusword;
  fb.error_code = s.error_code;
  fb.homed = homed_;
  fb.heartbeat_ok = s.heartbeat_ok;
  return fb;
}

void CanLiftDrive::write(const devices::LiftSetpoint& setpoint) {
  const int64_t rpdo1[2] = {master_.next_controlword(), to_increments(setpoint.position_m)};
  const int64_t rpdo2[1] = {to_increments(setpoint.velocity_mps)};
  master_.send_rpdo(1, rpdo1, 2);
  master_.send_rpdo(2, rpdo2, 1);
  master_.send_sync();
}

void CanLiftDrive::require_no_patient(bool patient_attached, const char* what) {
  if (patient_attached)
    throw Error(name() + " (node " + std::to_string(master_.options().node_id) + "): " + what +
                " refused: profile position and homing run only with no patient attached");
  if (master_.lifecycle() != devices::Lifecycle::Active)
    throw Error(name() + " (node " + std::to_string(master_.options().node_id) + "): " + what +
                " needs an active drive (call activate() first)");
}

void CanLiftDrive::back_to_csp() {
  master_.sdo_write(obj::kControlword, 0, cw::kEnableOperationCommand, 2);
  master_.sdo_write(obj::kTargetPosition, 0, master_.sdo_read(obj::kPositionActual, 0), 4);
  master_.sdo_write(obj::kModesOfOperation, 0, uint8_t(Mode::CyclicSynchronousPosition), 1);
  master_.set_mode(Mode::CyclicSynchronousPosition);
}

void CanLiftDrive::home(double home_position_m, bool patient_attached) {
  require_no_patient(patient_attached, "homing");
  if (!std::isfinite(home_position_m))
    throw Error(name() + ": home position " + std::to_string(home_position_m) + " is not finite");
  homed_ = false;
  master_.sdo_write(obj::kHomeOffset, 0, static_cast<uint32_t>(to_increments(home_position_m)), 4);
  master_.sdo_write(obj::kHomingMethod, 0, static_cast<uint8_t>(kHomingCurrentPosition), 1);
  master_.sdo_write(obj::kModesOfOperation, 0, uint8_t(Mode::Homing), 1);
  master_.set_mode(Mode::Homing);
  master_.sdo_write(obj::kControlword, 0, cw::kEnableOperationCommand | cw::kHomingStart, 2);
  const uint16_t s = master_.wait_for_status_bits(sw::kModeBit12 | sw::kModeBit13, 200, "homing");
  if (s & sw::kModeBit13) master_.fail("homing reported a homing error (statusword bit 13)");
  back_to_csp();
  homed_ = true;
}

void CanLiftDrive::move_to(double position_m, double speed_mps, bool patient_attached, int max_polls) {
  require_no_patient(patient_attached, "profile-position move");
  if (!std::isfinite(position_m) || !std::isfinite(speed_mps) || speed_mps <= 0.0)
    throw Error(name() + ": move_to(position " + std::to_string(position_m) + " m, speed " +
                std::to_string(speed_mps) + " m/s) needs a finite position and a positive speed");
  master_.sdo_write(obj::kModesOfOperation, 0, uint8_t(Mode::ProfilePosition), 1);
  master_.set_mode(Mode::ProfilePosition);
  master_.sdo_write(obj::kProfileVelocity, 0, static_cast<uint32_t>(to_increments(speed_mps)), 4);
  master_.sdo_write(obj::kTargetPosition, 0, static_cast<uint32_t>(to_increments(position_m)), 4);
  master_.sdo_write(obj::kControlword, 0, cw::kEnableOperationCommand, 2);
  master_.sdo_write(obj::kControlword, 0, cw::kEnableOperationCommand | cw::kNewSetpoint, 2);
  master_.wait_for_status_bits(sw::kModeBit12, 50, "profile-position set-point acknowledge");
  master_.sdo_write(obj::kControlword, 0, cw::kEnableOperationCommand, 2);
  master_.wait_for_status_bits(sw::kTargetReached, max_polls, "profile-position move");
  back_to_csp();
}

}  // namespace bws::cia402
