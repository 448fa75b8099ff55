#pragma once
// The faults the supervisor watches for, and the one fault -> safe-state table
// (docs/safety.md). Every fault has exactly one entry here: the state it forces,
// the BWS_SAFETY cause it is published with, and a stable name.
//
// Safe states are ordered: normal < degrade < hold < stop. The supervisor only
// ever escalates on its own; going back down is an explicit operator resume.

#include "core/types.hpp"

#include <cstdint>

namespace bws::supervisor {

// Values equal safety_state_t STATE_*.
enum class SafeState : int8_t { Normal = 0, Degrade = 1, Hold = 2, Stop = 3 };
const char* safe_state_name(SafeState s);

enum class Fault : uint8_t {
  // One per IMU, in bws::Segment order, so the published text names the sensor.
  ImuStalePelvis,
  ImuStaleThighR,
  ImuStaleShankR,
  ImuStaleThighL,
  ImuStaleShankL,
  PredictionMissing,      // no prediction within prediction_timeout_s after a cycle ended
  PredictionImplausible,  // the latest prediction was refused by its plausibility check
  LiftHeartbeatLost,      // heartbeat consumer timeout, or no fresh feedback for heartbeat_timeout_s
  TreadmillHeartbeatLost,
  LiftDriveFault,         // CiA 402 Fault / Fault reaction active
  TreadmillDriveFault,
  LiftDriveError,         // an EMCY / 0x603F error code while not (yet) in fault
  TreadmillDriveError,
  LoadCellRange,          // status bits set, non-finite, or outside the load-cell range
  LoadCellStale,          // no fresh reading for force_stale_s
  LoadCellStuck,          // fresh readings unchanged within stuck_tolerance_n for stuck_window_s
  ScriptError,            // the protocol host reports an error
  ScriptSilent,           // protocol host heartbeat older than script_timeout_s
  ConsoleLost,            // console link lost while a console-commanded motion runs
  BusOff,                 // the CAN controller is bus-off
  OperatorPause,          // operator (or SIGINT/SIGTERM) asks to pause
  OperatorStop,           // operator quick stop
  CaptureLost,            // the session can no longer be recorded (disk full, I/O error); latched
  Count
};
inline constexpr int kNumFaults = static_cast<int>(Fault::Count);

struct FaultPolicy {
  Fault fault;
  SafeState state;  // the state this fault forces (at least)
  int32_t cause;    // safety_state_t CAUSE_*
  const char* name; // stable identifier, e.g. "imu_stale_thigh_l"
};

// The table, indexed by Fault.
const FaultPolicy& policy(Fault f);
inline SafeState state_for(Fault f) { return policy(f).state; }
inline int32_t cause_for(Fault f) { return policy(f).cause; }
inline const char* fault_name(Fault f) { return policy(f).name; }

inline constexpr Fault imu_stale_fault(Segment s) {
  return static_cast<Fault>(static_cast<int>(Fault::ImuStalePelvis) + index(s));
}
// The segment of an ImuStale* fault.
Segment imu_segment(Fault f);
bool is_imu_fault(Fault f);

// Set of active faults, fixed size, no allocation.
class FaultSet {
 public:
  bool has(Fault f) const { return (bits_ >> static_cast<int>(f)) & 1u; }
  void set(Fault f, bool on) {
    const uint32_t bit = uint32_t{1} << static_cast<int>(f);
    bits_ = on ? (bits_ | bit) : (bits_ & ~bit);
  }
  bool empty() const { return bits_ == 0; }
  uint32_t bits() const { return bits_; }
  bool operator==(const FaultSet& o) const { return bits_ == o.bits_; }

 private:
  static_assert(kNumFaults <= 32, "FaultSet holds 32 faults");
  uint32_t bits_ = 0;
};

}  // namespace bws::supervisor
