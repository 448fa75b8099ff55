#include "session/supervisor/faults.hpp"

#include "bws/safety_state_t.hpp"
#include "core/error.hpp"

namespace bws::supervisor {
namespace {

using msg = bws::safety_state_t;

// The fault -> state table. Why each row keeps the patient supported is in
// docs/safety.md.
constexpr FaultPolicy kPolicy[kNumFaults] = {
    {Fault::ImuStalePelvis, SafeState::Degrade, msg::CAUSE_IMU_STALE, "imu_stale_pelvis"},
    {Fault::ImuStaleThighR, SafeState::Degrade, msg::CAUSE_IMU_STALE, "imu_stale_thigh_r"},
    {Fault::ImuStaleShankR, SafeState::Degrade, msg::CAUSE_IMU_STALE, "imu_stale_shank_r"},
    {Fault::ImuStaleThighL, SafeState::Degrade, msg::CAUSE_IMU_STALE, "imu_stale_thigh_l"},
    {Fault::ImuStaleShankL, SafeState::Degrade, msg::CAUSE_IMU_STALE, "imu_stale_shank_l"},
    {Fault::PredictionMissing, SafeState::Degrade, msg::CAUSE_PREDICTION, "prediction_missing"},
    {Fault::PredictionImplausible, SafeState::Degrade, msg::CAUSE_PREDICTION, "prediction_implausible"},
    {Fault::LiftHeartbeatLost, SafeState::Hold, msg::CAUSE_HEARTBEAT_LOST, "lift_heartbeat_lost"},
    {Fault::TreadmillHeartbeatLost, SafeState::Hold, msg::CAUSE_HEARTBEAT_LOST, "treadmill_heartbeat_lost"},
    {Fault::LiftDriveFault, SafeState::Stop, msg::CAUSE_DRIVE_FAULT, "lift_drive_fault"},
    {Fault::TreadmillDriveFault, SafeState::Stop, msg::CAUSE_DRIVE_FAULT, "treadmill_drive_fault"},
    {Fault::LiftDriveError, SafeState::Stop, msg::CAUSE_EMCY, "lift_drive_error"},
    {Fault::TreadmillDriveError, SafeState::Stop, msg::CAUSE_EMCY, "treadmill_drive_error"},
    {Fault::LoadCellRange, SafeState::Hold, msg::CAUSE_LOADCELL_RANGE, "load_cell_range"},
    {Fault::LoadCellStale, SafeState::Hold, msg::CAUSE_LOADCELL_RANGE, "load_cell_stale"},
    {Fault::LoadCellStuck, SafeState::Hold, msg::CAUSE_LOADCELL_STUCK, "load_cell_stuck"},
    {Fault::ScriptError, SafeState::Hold, msg::CAUSE_SCRIPT_ERROR, "script_error"},
    {Fault::ScriptSilent, SafeState::Hold, msg::CAUSE_SCRIPT_ERROR, "script_silent"},
    {Fault::ConsoleLost, SafeState::Hold, msg::CAUSE_CONSOLE_LOST, "console_lost"},
    {Fault::BusOff, SafeState::Stop, msg::CAUSE_BUS_OFF, "bus_off"},
    {Fault::OperatorPause, SafeState::Hold, msg::CAUSE_OPERATOR, "operator_pause"},
    {Fault::OperatorStop, SafeState::Stop, msg::CAUSE_OPERATOR, "operator_stop"},
    // Unrecorded motion with a patient is not acceptable: hold, never resumed.
    {Fault::CaptureLost, SafeState::Hold, msg::CAUSE_CAPTURE, "capture_lost"},
};

constexpr bool table_is_in_enum_order() {
  for (int i = 0; i < kNumFaults; ++i)
    if (static_cast<int>(kPolicy[i].fault) != i) return false;
  return true;
}
static_assert(table_is_in_enum_order(), "kPolicy rows must follow the Fault enum");
static_assert(static_cast<int>(SafeState::Stop) == msg::STATE_STOP && static_cast<int>(SafeState::Hold) == msg::STATE_HOLD &&
                  static_cast<int>(SafeState::Degrade) == msg::STATE_DEGRADE &&
                  static_cast<int>(SafeState::Normal) == msg::STATE_NORMAL,
              "SafeState values are safety_state_t STATE_*");
static_assert(imu_stale_fault(Segment::ShankL) == Fault::ImuStaleShankL, "IMU faults follow bws::Segment");

}  // namespace

const char* safe_state_name(SafeState s) {
  switch (s) {
    case SafeState::Normal: return "normal";
    case SafeState::Degrade: return "degrade";
    case SafeState::Hold: return "hold";
    case SafeState::Stop: return "stop";
  }
  return "unknown";
}

const FaultPolicy& policy(Fault f) {
  BWS_DEMAND(static_cast<int>(f) < kNumFaults);
  return kPolicy[static_cast<int>(f)];
}

bool is_imu_fault(Fault f) {
  const int i = static_cast<int>(f);
  return i >= static_cast<int>(Fault::ImuStalePelvis) && i <= static_cast<int>(Fault::ImuStaleShankL);
}

Segment imu_segment(Fault f) { return static_cast<Segment>(static_cast<int>(f) - static_cast<int>(Fault::ImuStalePelvis)); }

}  // namespace bws::supervisor
