#pragma once
// CiA 402 (IEC 61800-7-201) drive state machine, pure logic, no bus.
//
//   master side: decode the statusword (0x6041) into the drive's real state and
//                plan the next controlword (0x6040) towards a wanted state;
//   slave side:  given the state, the controlword and the fault input, the next
//                state and the statusword the drive reports (used by the
//                simulated drive node, sim_drive_node.hpp).
//
// Transition numbers in comments are those of CiA 402 figure "state machine".
// Everything here is constexpr-free plain functions: no allocation, no throw,
// so it runs on the control thread.

#include "core/devices.hpp"

#include <cstdint>

namespace bws::cia402 {

using devices::DriveState;

// ---- controlword (0x6040) ----------------------------------------------------
namespace cw {
inline constexpr uint16_t kSwitchOn = 1u << 0;
inline constexpr uint16_t kEnableVoltage = 1u << 1;
inline constexpr uint16_t kQuickStop = 1u << 2;  // active LOW: 0 requests quick stop
inline constexpr uint16_t kEnableOperation = 1u << 3;
inline constexpr uint16_t kFaultReset = 1u << 7;  // acts on the rising edge
inline constexpr uint16_t kHalt = 1u << 8;
// Profile position: bit 4 "new set-point", bit 5 "change set immediately".
inline constexpr uint16_t kNewSetpoint = 1u << 4;
inline constexpr uint16_t kChangeImmediately = 1u << 5;
// Homing: bit 4 "homing operation start".
inline constexpr uint16_t kHomingStart = 1u << 4;

inline constexpr uint16_t kDisableVoltage = 0x0000;
inline constexpr uint16_t kQuickStopCommand = 0x0002;
inline constexpr uint16_t kShutdown = 0x0006;
inline constexpr uint16_t kSwitchOnCommand = 0x0007;  // also "disable operation"
inline constexpr uint16_t kEnableOperationCommand = 0x000F;
inline constexpr uint16_t kFaultResetCommand = 0x0080;
}  // namespace cw

// The device-control command a controlword carries (bits 0-3 and 7).
enum class Command : uint8_t {
  DisableVoltage,   // xxxx xx0x  (bit 7 clear)
  QuickStop,        // xxxx x01x
  Shutdown,         // xxxx x110
  SwitchOn,         // xxxx 0111  (= disable operation)
  EnableOperation,  // xxxx 1111
  FaultReset,       // bit 7 set (the edge is judged by the caller)
};
Command decode_controlword(uint16_t controlword);
const char* command_name(Command c);

// ---- statusword (0x6041) -----------------------------------------------------
namespace sw {
inline constexpr uint16_t kReadyToSwitchOn = 1u << 0;
inline constexpr uint16_t kSwitchedOn = 1u << 1;
inline constexpr uint16_t kOperationEnabled = 1u << 2;
inline constexpr uint16_t kFault = 1u << 3;
inline constexpr uint16_t kVoltageEnabled = 1u << 4;
inline constexpr uint16_t kQuickStop = 1u << 5;  // active LOW: 0 = quick stop active
inline constexpr uint16_t kSwitchOnDisabled = 1u << 6;
inline constexpr uint16_t kWarning = 1u << 7;
inline constexpr uint16_t kRemote = 1u << 9;
inline constexpr uint16_t kTargetReached = 1u << 10;
// Mode specific bit 12: CSP/CSV "drive follows the command value",
// profile position "set-point acknowledge", homing "homing attained".
inline constexpr uint16_t kModeBit12 = 1u << 12;
// Mode specific bit 13: CSP/PP "following error", homing "homing error".
inline constexpr uint16_t kModeBit13 = 1u << 13;
}  // namespace sw

// Decodes by the CiA 402 masks: 0x004F for not ready / switch on disabled /
// fault reaction active / fault, 0x006F for the other four. Returns false for a
// pattern that is none of the eight states (state left unchanged).
bool decode_statusword(uint16_t statusword, DriveState& state);

// The state bits (mask 0x006F plus voltage enabled) a drive reports in a state;
// the caller ORs in remote, target reached, mode bits.
uint16_t statusword_state_bits(DriveState state);

// ---- master: transition planner ----------------------------------------------
// Next controlword to move a drive from `current` (decoded) towards `wanted`
// (one of SwitchOnDisabled, ReadyToSwitchOn, SwitchedOn, OperationEnabled,
// QuickStopActive). In Fault it issues the fault-reset edge: the reset bit is
// set only if the previous controlword had it clear, otherwise it sends 0x0000
// first so the drive sees a rising edge. Fault reaction active and not ready to
// switch on are waited out with disable voltage.
uint16_t plan_controlword(DriveState current, DriveState wanted, uint16_t previous_controlword);

// ---- slave: state machine ----------------------------------------------------
struct SlaveInputs {
  uint16_t controlword = 0;
  uint16_t previous_controlword = 0;  // for the fault-reset rising edge
  bool fault_present = false;         // an active fault cause (power stage, injected)
  bool refuse_enable = false;         // fault injection: ignore shutdown, stay switch on disabled
  bool self_test_done = true;         // not ready to switch on -> switch on disabled (transition 1)
};

// One evaluation of the slave state machine (one transition at most per call,
// as a drive evaluates it once per cycle). Quick stop option code 6 behaviour:
// the drive stops on the quick-stop ramp and STAYS in quick stop active with
// the power stage on (a lift must hold its load), leaving by disable voltage
// (transition 12) or enable operation (transition 16).
DriveState slave_next_state(DriveState state, const SlaveInputs& in);

// Whether the power stage is energised (and the brake released) in a state.
bool power_stage_on(DriveState state);

}  // namespace bws::cia402
