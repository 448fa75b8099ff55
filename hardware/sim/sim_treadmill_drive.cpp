#include "hardware/sim/sim_treadmill_drive.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <sstream>
#include <utility>

namespace bws::sim {

using devices::DriveState;
using devices::Lifecycle;

SimTreadmillDrive::SimTreadmillDrive(Plant& plant, const DeviceConfig& config, std::string name)
    : plant_(plant), config_(config), name_(std::move(name)) {}

void SimTreadmillDrive::configure() {
  validate(config_);
  if (lifecycle_ == Lifecycle::Active) deactivate();
  lifecycle_ = Lifecycle::Configured;
  state_ = DriveState::SwitchOnDisabled;
}

void SimTreadmillDrive::activate() {
  if (lifecycle_ != Lifecycle::Configured && lifecycle_ != Lifecycle::Active) {
    throw Error(name_ + ": activate() needs configure() first");
  }
  plant_.belt().set_enabled(true);
  if (!plant_.belt().enabled()) {
    std::ostringstream os;
    os << name_ << ": cannot enable the belt: drive fault 0x" << std::hex << plant_.belt().fault_code();
    throw Error(os.str());
  }
  lifecycle_ = Lifecycle::Active;
  state_ = DriveState::OperationEnabled;
}

void SimTreadmillDrive::deactivate() {
  plant_.belt().set_enabled(false);
  if (lifecycle_ == Lifecycle::Active) lifecycle_ = Lifecycle::Configured;
  if (state_ != DriveState::Fault) state_ = DriveState::SwitchOnDisabled;
}

void SimTreadmillDrive::update_state() {
  const uint16_t code = plant_.belt().fault_code();
  if (code != 0) {
    state_ = DriveState::Fault;
    last_error_ = code;
  }
  if (lifecycle_ == Lifecycle::Unconfigured) state_ = DriveState::NotReadyToSwitchOn;
}

devices::TreadmillFeedback SimTreadmillDrive::read() {
  update_state();
  if (!link_.deliver()) {
    devices::TreadmillFeedback stale = last_;
    stale.fresh = false;
    stale.heartbeat_ok = !link_.heartbeat_lost;
    return stale;
  }
  devices::TreadmillFeedback fb;
  fb.t_us = plant_.t_ns() / 1000;
  fb.fresh = true;
  fb.speed_mps = plant_.belt().velocity_mps();
  fb.state = state_;
  fb.error_code = last_error_;
  fb.heartbeat_ok = true;
  last_ = fb;
  return fb;
}

void SimTreadmillDrive::write(double speed_target_mps) {
  update_state();
  if (lifecycle_ != Lifecycle::Active || state_ != DriveState::OperationEnabled) return;
  const double vmax = config_.treadmill.speed_max_mps;
  plant_.belt().set_target_velocity(std::clamp(speed_target_mps, -vmax, vmax));
}

void SimTreadmillDrive::fault_reset() {
  if (state_ != DriveState::Fault) return;
  plant_.belt().clear_fault();
  if (plant_.belt().fault_code() == 0) {
    state_ = DriveState::SwitchOnDisabled;
    last_error_ = 0;
  }
}

}  // namespace bws::sim
