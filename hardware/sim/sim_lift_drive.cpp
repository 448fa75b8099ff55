#include "hardware/sim/sim_lift_drive.hpp"

#include "core/error.hpp"
#include "hardware/sim/drive_status.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace bws::sim {

using devices::DriveState;
using devices::Lifecycle;

SimLiftDrive::SimLiftDrive(Plant& plant, const DeviceConfig& config, std::string name)
    : plant_(plant), config_(config), name_(std::move(name)) {}

void SimLiftDrive::configure() {
  validate(config_);
  if (lifecycle_ == Lifecycle::Active) deactivate();
  lifecycle_ = Lifecycle::Configured;
  state_ = DriveState::SwitchOnDisabled;
}

void SimLiftDrive::activate() {
  if (lifecycle_ != Lifecycle::Configured && lifecycle_ != Lifecycle::Active) {
    throw Error(name_ + ": activate() needs configure() first");
  }
  plant_.lift().set_enabled(true);
  if (!plant_.lift().enabled()) {
    std::ostringstream os;
    os << name_ << ": cannot enable the lift: drive fault 0x" << std::hex << plant_.lift().fault_code();
    throw Error(os.str());
  }
  lifecycle_ = Lifecycle::Active;
  state_ = DriveState::OperationEnabled;
}

void SimLiftDrive::deactivate() {
  plant_.lift().set_enabled(false);
  if (lifecycle_ == Lifecycle::Active) lifecycle_ = Lifecycle::Configured;
  if (state_ != DriveState::Fault) state_ = DriveState::SwitchOnDisabled;
}

void SimLiftDrive::update_state() {
  const uint16_t code = plant_.lift().fault_code();
  if (code != 0) {
    state_ = DriveState::Fault;
    last_error_ = code;
  }
  if (state_ == DriveState::QuickStopActive) command_quick_stop_ramp();
}

void SimLiftDrive::command_quick_stop_ramp() {
  const double d = plant_.parameters().lift.quick_stop_decel_mps2;
  const double t = static_cast<double>(plant_.t_ns() - qs_t0_ns_) * 1e-9;
  const double t_stop = std::fabs(qs_v0_) / d;
  const double s = std::min(t, t_stop);
  const double sign = qs_v0_ >= 0.0 ? 1.0 : -1.0;
  const double v = qs_v0_ - sign * d * s;
  const double x = qs_x0_ + qs_v0_ * s - 0.5 * sign * d * s * s;
  plant_.lift().set_target(x, v);
}

devices::LiftFeedback SimLiftDrive::read() {
  update_state();
  if (lifecycle_ == Lifecycle::Unconfigured) state_ = DriveState::NotReadyToSwitchOn;
  if (!link_.deliver()) {
    devices::LiftFeedback stale = last_;
    stale.fresh = false;
    stale.heartbeat_ok = !link_.heartbeat_lost;
    return stale;
  }
  devices::LiftFeedback fb;
  fb.t_us = plant_.t_ns() / 1000;
  fb.fresh = true;
  fb.position_m = plant_.lift().position_m();
  fb.velocity_mps = plant_.lift().velocity_mps();
  fb.state = state_;
  fb.statusword = statusword_for(state_);
  fb.error_code = last_error_;
  fb.homed = lifecycle_ != Lifecycle::Unconfigured;  // absolute encoder: referenced once configured
  fb.heartbeat_ok = true;
  last_ = fb;
  return fb;
}

void SimLiftDrive::write(const devices::LiftSetpoint& setpoint) {
  update_state();
  if (lifecycle_ != Lifecycle::Active || state_ != DriveState::OperationEnabled) return;
  const double x = std::clamp(setpoint.position_m, config_.lift.position_min_m, config_.lift.position_max_m);
  const double v = x == setpoint.position_m ? setpoint.velocity_mps : 0.0;
  plant_.lift().set_target(x, v);
}

void SimLiftDrive::quick_stop() {
  update_state();
  if (state_ != DriveState::OperationEnabled) return;
  qs_x0_ = plant_.lift().position_m();  // the drive ramps from what its encoder says
  qs_v0_ = plant_.lift().velocity_mps();
  qs_t0_ns_ = plant_.t_ns();
  state_ = DriveState::QuickStopActive;
  command_quick_stop_ramp();
}

void SimLiftDrive::fault_reset() {
  if (state_ != DriveState::Fault) return;
  plant_.lift().clear_fault();
  if (plant_.lift().fault_code() == 0) {
    state_ = DriveState::SwitchOnDisabled;  // CiA 402: fault reset -> switch on disabled
    last_error_ = 0;
  }
}

}  // namespace bws::sim
