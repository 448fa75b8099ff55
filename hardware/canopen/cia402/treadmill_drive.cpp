#include "hardware/canopen/cia402/treadmill_drive.hpp"

#include <utility>

namespace bws::cia402 {

CanTreadmillDrive::CanTreadmillDrive(can::Bus& bus, DriveOptions options)
    : master_(bus, std::move(options), Mode::CyclicSynchronousVelocity) {}

devices::TreadmillFeedback CanTreadmillDrive::read() {
  devices::TreadmillFeedback fb;
  fb.fresh = master_.poll();
  const DriveStatus s = master_.status();
  fb.t_us = s.last_tpdo_us;
  fb.speed_mps = to_metres(s.velocity_inc);
  fb.state = s.state;
  fb.error_code = s.error_code;
  fb.heartbeat_ok = s.heartbeat_ok;
  return fb;
}

void CanTreadmillDrive::write(double speed_target_mps) {
  const int64_t rpdo1[2] = {master_.next_controlword(), to_increments(speed_target_mps)};
  master_.send_rpdo(1, rpdo1, 2);
  master_.send_sync();
}

}  // namespace bws::cia402
