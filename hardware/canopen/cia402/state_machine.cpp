#include "hardware/canopen/cia402/state_machine.hpp"

namespace bws::cia402 {

Command decode_controlword(uint16_t c) {
  if (c & cw::kFaultReset) return Command::FaultReset;
  if (!(c & cw::kEnableVoltage)) return Command::DisableVoltage;
  if (!(c & cw::kQuickStop)) return Command::QuickStop;
  if (!(c & cw::kSwitchOn)) return Command::Shutdown;
  if (!(c & cw::kEnableOperation)) return Command::SwitchOn;
  return Command::EnableOperation;
}

const char* command_name(Command c) {
  switch (c) {
    case Command::DisableVoltage: return "disable voltage";
    case Command::QuickStop: return "quick stop";
    case Command::Shutdown: return "shutdown";
    case Command::SwitchOn: return "switch on";
    case Command::EnableOperation: return "enable operation";
    case Command::FaultReset: return "fault reset";
  }
  return "unknown";
}

bool decode_statusword(uint16_t s, DriveState& state) {
  switch (s & 0x004F) {
    case 0x0000: state = DriveState::NotReadyToSwitchOn; return true;
    case 0x0040: state = DriveState::SwitchOnDisabled; return true;
    case 0x000F: state = DriveState::FaultReactionActive; return true;
    case 0x0008: state = DriveState::Fault; return true;
    default: break;
  }
  switch (s & 0x006F) {
    case 0x0021: state = DriveState::ReadyToSwitchOn; return true;
    case 0x0023: state = DriveState::SwitchedOn; return true;
    case 0x0027: state = DriveState::OperationEnabled; return true;
    case 0x0007: state = DriveState::QuickStopActive; return true;
    default: return false;
  }
}

uint16_t statusword_state_bits(DriveState state) {
  switch (state) {
    case DriveState::NotReadyToSwitchOn: return 0x0000;
    case DriveState::SwitchOnDisabled: return sw::kSwitchOnDisabled;
    case DriveState::ReadyToSwitchOn: return 0x0021 | sw::kVoltageEnabled;
    case DriveState::SwitchedOn: return 0x0023 | sw::kVoltageEnabled;
    case DriveState::OperationEnabled: return 0x0027 | sw::kVoltageEnabled;
    case DriveState::QuickStopActive: return 0x0007 | sw::kVoltageEnabled;
    case DriveState::FaultReactionActive: return 0x000F;
    case DriveState::Fault: return 0x0008;
  }
  return 0x0000;
}

uint16_t plan_controlword(DriveState current, DriveState wanted, uint16_t previous) {
  using S = DriveState;
  switch (current) {
    case S::NotReadyToSwitchOn:
    case S::FaultReactionActive:
      return cw::kDisableVoltage;  // nothing to command: the drive moves on by itself
    case S::Fault:
      // Rising edge of bit 7 (transition 15); clear it first if it is still high.
      return (previous & cw::kFaultReset) ? cw::kDisableVoltage : cw::kFaultResetCommand;
    default: break;
  }
  switch (wanted) {
    case S::SwitchOnDisabled: return cw::kDisableVoltage;  // 7, 9, 10, 12
    case S::ReadyToSwitchOn: return cw::kShutdown;         // 2, 6, 8
    case S::SwitchedOn:
      return current == S::SwitchOnDisabled ? cw::kShutdown : cw::kSwitchOnCommand;  // 2 then 3 / 5
    case S::OperationEnabled:
      if (current == S::SwitchOnDisabled) return cw::kShutdown;      // 2
      if (current == S::ReadyToSwitchOn) return cw::kSwitchOnCommand; // 3
      return cw::kEnableOperationCommand;                              // 4, 16, hold
    case S::QuickStopActive:
      // Quick stop exists only from operation enabled (11); from the lower
      // states the drive is already stopped, so it is left disabled.
      if (current == S::OperationEnabled || current == S::QuickStopActive) return cw::kQuickStopCommand;
      return cw::kDisableVoltage;
    default: return cw::kDisableVoltage;
  }
}

DriveState slave_next_state(DriveState state, const SlaveInputs& in) {
  using S = DriveState;
  if (in.fault_present && state != S::Fault && state != S::FaultReactionActive)
    return S::FaultReactionActive;  // 13
  const Command c = decode_controlword(in.controlword);
  switch (state) {
    case S::NotReadyToSwitchOn:
      return in.self_test_done ? S::SwitchOnDisabled : state;  // 1
    case S::SwitchOnDisabled:
      if (c == Command::Shutdown && !in.refuse_enable) return S::ReadyToSwitchOn;  // 2
      return state;
    case S::ReadyToSwitchOn:
      if (c == Command::SwitchOn || c == Command::EnableOperation) return S::SwitchedOn;  // 3
      if (c == Command::DisableVoltage || c == Command::QuickStop) return S::SwitchOnDisabled;  // 7
      return state;
    case S::SwitchedOn:
      if (c == Command::EnableOperation) return S::OperationEnabled;  // 4
      if (c == Command::Shutdown) return S::ReadyToSwitchOn;          // 6
      if (c == Command::DisableVoltage || c == Command::QuickStop) return S::SwitchOnDisabled;  // 10
      return state;
    case S::OperationEnabled:
      if (c == Command::SwitchOn) return S::SwitchedOn;              // 5
      if (c == Command::Shutdown) return S::ReadyToSwitchOn;         // 8
      if (c == Command::DisableVoltage) return S::SwitchOnDisabled;  // 9
      if (c == Command::QuickStop) return S::QuickStopActive;        // 11
      return state;
    case S::QuickStopActive:
      if (c == Command::DisableVoltage) return S::SwitchOnDisabled;  // 12
      if (c == Command::EnableOperation) return S::OperationEnabled; // 16
      return state;
    case S::FaultReactionActive:
      return S::Fault;  // 14: the reaction (brake, power off) completes in one cycle
    case S::Fault: {
      const bool edge = (in.controlword & cw::kFaultReset) && !(in.previous_controlword & cw::kFaultReset);
      return (edge && !in.fault_present) ? S::SwitchOnDisabled : state;  // 15
    }
  }
  return state;
}

bool power_stage_on(DriveState state) {
  return state == DriveState::OperationEnabled || state == DriveState::QuickStopActive;
}

}  // namespace bws::cia402
