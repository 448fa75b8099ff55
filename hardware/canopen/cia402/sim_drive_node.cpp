#include "hardware/canopen/cia402/sim_drive_node.hpp"

#include "hardware/canopen/cob_id.hpp"
#include "hardware/canopen/emcy.hpp"
#include "hardware/canopen/pdo_config.hpp"

#include <algorithm>
#include <cmath>

namespace bws::cia402 {

namespace {
constexpr double kPositionWindowM = 1e-4;  // profile position "target reached" window [m]

can::Frame heartbeat_frame(uint8_t node, canopen::NmtState state) {
  can::Frame f;
  f.id = canopen::heartbeat_cob_id(node);
  f.len = 1;
  f.data[0] = static_cast<uint8_t>(state);
  return f;
}
}  // namespace

SimDriveNode::SimDriveNode(can::Bus& bus, uint8_t node_id, sim::PositionAxis& axis)
    : SimDriveNode(bus, node_id, &axis, nullptr) {}
SimDriveNode::SimDriveNode(can::Bus& bus, uint8_t node_id, sim::VelocityAxis& axis)
    : SimDriveNode(bus, node_id, nullptr, &axis) {}

SimDriveNode::SimDriveNode(can::Bus& bus, uint8_t node_id, sim::PositionAxis* pos, sim::VelocityAxis* vel)
    : bus_(bus), node_(node_id), pos_axis_(pos), vel_axis_(vel), sdo_(bus, od_, node_id) {
  using canopen::OdType;
  constexpr auto RO = canopen::OdAccess::ReadOnly;
  od_.add(obj::kErrorRegister, 0, OdType::U8, 0, RO);
  od_.add(obj::kHeartbeatTime, 0, OdType::U16, 0);
  od_.add(obj::kErrorCode, 0, OdType::U16, 0, RO);
  od_.add(obj::kControlword, 0, OdType::U16, 0);
  od_.add(obj::kStatusword, 0, OdType::U16, 0, RO);
  od_.add(obj::kQuickStopOption, 0, OdType::I16, 6, RO);
  const int8_t default_mode = pos ? int8_t(Mode::CyclicSynchronousPosition) : int8_t(Mode::CyclicSynchronousVelocity);
  od_.add(obj::kModesOfOperation, 0, OdType::I8, default_mode);
  od_.add(obj::kModesDisplay, 0, OdType::I8, default_mode, RO);
  od_.add(obj::kPositionActual, 0, OdType::I32, 0, RO);
  od_.add(obj::kVelocityActual, 0, OdType::I32, 0, RO);
  od_.add(obj::kTargetPosition, 0, OdType::I32, 0);
  od_.add(obj::kHomeOffset, 0, OdType::I32, 0);
  od_.add(obj::kProfileVelocity, 0, OdType::U32, 50000);
  od_.add(obj::kHomingMethod, 0, OdType::I8, kHomingCurrentPosition);
  od_.add(obj::kVelocityOffset, 0, OdType::I32, 0);
  od_.add(obj::kTargetVelocity, 0, OdType::I32, 0);
  const bool lift = pos != nullptr;
  od_.on_write(obj::kModesOfOperation, 0, [lift](uint16_t, uint8_t, const std::vector<uint8_t>& v) -> uint32_t {
    const auto m = static_cast<int8_t>(v.empty() ? 0 : v[0]);
    const bool supported = lift ? (m == int8_t(Mode::ProfilePosition) || m == int8_t(Mode::Homing) ||
                                   m == int8_t(Mode::CyclicSynchronousPosition))
                                : m == int8_t(Mode::CyclicSynchronousVelocity);
    return supported ? 0 : canopen::abort_code::kInvalidValue;
  });
  for (int n = 1; n <= kPdos; ++n) {
    canopen::add_pdo_objects(od_, canopen::PdoKind::Rpdo, n, canopen::rpdo_cob_id(n, node_));
    canopen::add_pdo_objects(od_, canopen::PdoKind::Tpdo, n, canopen::tpdo_cob_id(n, node_));
  }
}

void SimDriveNode::send_emcy(uint16_t code, uint8_t error_register) {
  canopen::Emcy e;
  e.node = node_;
  e.code = code;
  e.error_register = error_register;
  bus_.send(canopen::encode_emcy(e));
}

uint16_t SimDriveNode::axis_fault() const {
  return pos_axis_ ? pos_axis_->fault_code() : vel_axis_->fault_code();
}

void SimDriveNode::boot() {
  booted_ = true;
  state_ = DriveState::NotReadyToSwitchOn;
  nmt_ = canopen::NmtState::PreOperational;
  bus_.send(heartbeat_frame(node_, canopen::NmtState::BootUp));  // a lost frame is lost, as on a wire
  last_heartbeat_us_ = last_t_us_;
}

void SimDriveNode::tick(int64_t t_us) {
  const double dt_s = booted_ ? std::max<int64_t>(0, t_us - last_t_us_) * 1e-6 : 0.0;
  last_t_us_ = t_us;
  if (!booted_) boot();

  sync_seen_ = false;
  can::Frame f;
  while (bus_.receive(f))
    if (nmt_ == canopen::NmtState::Stopped || !sdo_.on_frame(f)) handle(f);  // stopped: NMT only
  if (sync_seen_) on_sync();

  if (injected_fault_) {
    latched_fault_ = injected_fault_;
    injected_fault_ = 0;
  }
  run_state_machine();
  run_mode(dt_s);
  update_actuals(dt_s);
  previous_cw_ = static_cast<uint16_t>(get(obj::kControlword));

  if (sync_seen_ && nmt_ == canopen::NmtState::Operational && !drop_tpdo_) send_tpdos();

  const int64_t heartbeat_us = get(obj::kHeartbeatTime) * 1000;
  if (heartbeat_enabled_ && heartbeat_us > 0 && t_us - last_heartbeat_us_ >= heartbeat_us) {
    bus_.send(heartbeat_frame(node_, nmt_));
    last_heartbeat_us_ = t_us;
  }
}

void SimDriveNode::handle(const can::Frame& f) {
  if (f.flags & (can::Frame::kExtended | can::Frame::kRemote | can::Frame::kError)) return;
  const canopen::CobInfo cob = canopen::classify_cob_id(f.id);
  if (cob.kind == canopen::CobKind::Nmt) {
    if (f.len != 2) { ++malformed_; return; }
    if (f.data[1] != 0 && f.data[1] != node_) return;
    switch (static_cast<canopen::NmtCommand>(f.data[0])) {
      case canopen::NmtCommand::Start:
        take_pdo_configuration();
        nmt_ = canopen::NmtState::Operational;
        break;
      case canopen::NmtCommand::Stop: nmt_ = canopen::NmtState::Stopped; break;
      case canopen::NmtCommand::EnterPreOperational: nmt_ = canopen::NmtState::PreOperational; break;
      case canopen::NmtCommand::ResetNode:
      case canopen::NmtCommand::ResetCommunication: boot(); break;
      default: ++malformed_; break;
    }
    return;
  }
  if (cob.kind == canopen::CobKind::Sync) {
    if (f.len > 1) { ++malformed_; return; }
    sync_seen_ = true;
    ++syncs_;
    return;
  }
  if (nmt_ != canopen::NmtState::Operational) return;
  for (Pdo& p : rpdo_) {
    if (!p.valid || f.id != (p.cob_id & 0x7FF)) continue;
    if (f.len != p.mapping.payload_bytes()) { ++malformed_; return; }  // wrong DLC for the mapping: ignored
    p.frame = f;
    p.pending = true;
    return;
  }
}

void SimDriveNode::take_pdo_configuration() {
  for (int n = 1; n <= kPdos; ++n) {
    for (auto kind : {canopen::PdoKind::Rpdo, canopen::PdoKind::Tpdo}) {
      Pdo& p = (kind == canopen::PdoKind::Rpdo ? rpdo_ : tpdo_)[n - 1];
      p.cob_id = canopen::pdo_cob_id_from_od(od_, kind, n);
      p.mapping = canopen::pdo_mapping_from_od(od_, kind, n);
      p.valid = !(p.cob_id & canopen::kPdoInvalidBit) && !p.mapping.entries.empty();
      p.pending = false;
    }
  }
}

void SimDriveNode::on_sync() {
  // Synchronous RPDOs (transmission type 1): what arrived since the last SYNC
  // takes effect now, all at once.
  std::array<int64_t, 8> values{};
  for (Pdo& p : rpdo_) {
    if (!p.pending) continue;
    p.pending = false;
    const size_t n = p.mapping.entries.size();
    if (!canopen::unpack_pdo(p.mapping, p.frame, values.data(), n)) { ++malformed_; continue; }
    for (size_t i = 0; i < n; ++i) od_.set_int(p.mapping.entries[i].index, p.mapping.entries[i].sub, values[i]);
  }
}

void SimDriveNode::run_state_machine() {
  const uint16_t cw_now = static_cast<uint16_t>(get(obj::kControlword));
  const bool reset_edge = (cw_now & cw::kFaultReset) && !(previous_cw_ & cw::kFaultReset);
  if (state_ == DriveState::Fault && reset_edge) {
    latched_fault_ = 0;
    if (pos_axis_) pos_axis_->clear_fault(); else vel_axis_->clear_fault();
  }
  SlaveInputs in;
  in.controlword = cw_now;
  in.previous_controlword = previous_cw_;
  in.fault_present = latched_fault_ != 0 || axis_fault() != 0;
  in.refuse_enable = refuse_enable_;
  const DriveState before = state_;
  state_ = slave_next_state(state_, in);

  if (state_ == DriveState::FaultReactionActive && before != state_) {
    const uint16_t code = latched_fault_ ? latched_fault_ : axis_fault();
    set(obj::kErrorCode, code);
    set(obj::kErrorRegister, 0x01);  // generic error
    send_emcy(code, 0x01);
  }
  if (before == DriveState::Fault && state_ == DriveState::SwitchOnDisabled) {
    set(obj::kErrorCode, 0);
    set(obj::kErrorRegister, 0);
    send_emcy(0x0000, 0x00);  // "error reset or no error"
  }
  const double encoder_m = pos_axis_ ? pos_axis_->position_m() : 0.0;
  if (state_ == DriveState::QuickStopActive && before != state_) hold_position_m_ = encoder_m;
  if (state_ == DriveState::OperationEnabled && before != state_) {
    pp_command_m_ = pp_goal_m_ = encoder_m;
    pp_acknowledged_ = false;
  }
  const bool on = power_stage_on(state_);
  if (pos_axis_) pos_axis_->set_enabled(on); else vel_axis_->set_enabled(on);
}

void SimDriveNode::run_mode(double dt_s) {
  const auto mode = static_cast<int8_t>(get(obj::kModesOfOperation));
  set(obj::kModesDisplay, mode);
  const uint16_t cw_now = static_cast<uint16_t>(get(obj::kControlword));
  const bool bit4_edge = (cw_now & cw::kNewSetpoint) && !(previous_cw_ & cw::kNewSetpoint);

  if (vel_axis_) {
    const double v = state_ == DriveState::OperationEnabled ? get(obj::kTargetVelocity) / kIncrementsPerMetre : 0.0;
    vel_axis_->set_target_velocity(v);  // quick stop: the belt ramps to 0 on the axis's own ramp
    return;
  }
  const double encoder_m = pos_axis_->position_m();
  if (state_ == DriveState::QuickStopActive) {
    pos_axis_->set_target(hold_position_m_, 0.0);
    return;
  }
  if (state_ != DriveState::OperationEnabled) {
    pos_axis_->set_target(encoder_m, 0.0);  // nothing to follow; the brake holds
    return;
  }
  const double target_m = to_metres(static_cast<int32_t>(get(obj::kTargetPosition))) - home_offset_m_;
  switch (mode) {
    case int8_t(Mode::CyclicSynchronousPosition):
      pos_axis_->set_target(target_m, get(obj::kVelocityOffset) / kIncrementsPerMetre);
      break;
    case int8_t(Mode::ProfilePosition): {
      if (bit4_edge) {
        pp_goal_m_ = target_m;
        pp_acknowledged_ = true;
      }
      if (!(cw_now & cw::kNewSetpoint)) pp_acknowledged_ = false;
      const double speed = get(obj::kProfileVelocity) / kIncrementsPerMetre;
      const double step = speed * dt_s;
      const double diff = pp_goal_m_ - pp_command_m_;
      const double move = std::clamp(diff, -step, step);
      pp_command_m_ += move;
      pos_axis_->set_target(pp_command_m_, dt_s > 0 ? move / dt_s : 0.0);
      break;
    }
    case int8_t(Mode::Homing):
      if (bit4_edge) {
        if (get(obj::kHomingMethod) == kHomingCurrentPosition) {
          home_offset_m_ = to_metres(static_cast<int32_t>(get(obj::kHomeOffset))) - encoder_m;
          homing_attained_ = true;
          homing_error_ = false;
        } else {
          homing_error_ = true;
        }
      }
      pos_axis_->set_target(encoder_m, 0.0);
      break;
    default:
      pos_axis_->set_target(encoder_m, 0.0);
      break;
  }
}

void SimDriveNode::update_actuals(double dt_s) {
  const auto mode = static_cast<int8_t>(get(obj::kModesDisplay));
  uint16_t status = statusword_state_bits(state_) | sw::kRemote;
  if (pos_axis_) {
    const double reported_m = pos_axis_->position_m() + home_offset_m_;
    set(obj::kPositionActual, to_increments(reported_m));
    set(obj::kVelocityActual, to_increments(pos_axis_->velocity_mps()));
    if (state_ == DriveState::OperationEnabled) {
      if (mode == int8_t(Mode::CyclicSynchronousPosition)) status |= sw::kModeBit12;
      if (mode == int8_t(Mode::ProfilePosition)) {
        if (pp_acknowledged_) status |= sw::kModeBit12;
        if (pp_command_m_ == pp_goal_m_ && std::abs(pos_axis_->position_m() - pp_goal_m_) < kPositionWindowM)
          status |= sw::kTargetReached;
      }
      if (mode == int8_t(Mode::Homing)) {
        if (homing_attained_) status |= sw::kModeBit12 | sw::kTargetReached;
        if (homing_error_) status |= sw::kModeBit13 | sw::kTargetReached;
      }
    }
  } else {
    belt_position_m_ += vel_axis_->velocity_mps() * dt_s;
    set(obj::kPositionActual, to_increments(belt_position_m_));
    set(obj::kVelocityActual, to_increments(vel_axis_->velocity_mps()));
    if (state_ == DriveState::OperationEnabled && mode == int8_t(Mode::CyclicSynchronousVelocity))
      status |= sw::kModeBit12;
  }
  set(obj::kStatusword, status);
}

void SimDriveNode::send_tpdos() {
  std::array<int64_t, 8> values{};
  for (const Pdo& p : tpdo_) {
    if (!p.valid) continue;
    const size_t n = p.mapping.entries.size();
    for (size_t i = 0; i < n; ++i) values[i] = od_.get_int(p.mapping.entries[i].index, p.mapping.entries[i].sub);
    can::Frame f;
    f.id = p.cob_id & 0x7FF;
    canopen::pack_pdo(p.mapping, values.data(), n, f);
    bus_.send(f);
  }
}

}  // namespace bws::cia402
