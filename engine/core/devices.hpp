#pragma once
// Device interfaces the engine declares and hardware/ implements (DESIGN.md §5).
// The same control loop drives simulated devices (hardware/sim), CANopen drives
// on a CAN bus (hardware/canopen) and, in replay, devices fed from a log.
//
// Threading: configure()/activate()/deactivate() may block (SDO traffic, bus
// set-up) and are never called on the control thread. read()/write() are
// called once per control tick on the control thread and must not block,
// allocate or throw.
//
// Units: SI. Lift position z is the harness attachment height above the belt,
// z up (the convention of lift_command_t).

#include <cstdint>
#include <string>

namespace bws::devices {

// CiA 402 drive state, decoded from the statusword (object 0x6041), never
// assumed from the last command. Values match lift_state_t DRIVE_*.
enum class DriveState : int8_t {
  NotReadyToSwitchOn = 0,
  SwitchOnDisabled = 1,
  ReadyToSwitchOn = 2,
  SwitchedOn = 3,
  OperationEnabled = 4,
  QuickStopActive = 5,
  FaultReactionActive = 6,
  Fault = 7,
};
const char* drive_state_name(DriveState s);

// Device lifecycle: configure -> activate -> deactivate, with error from any state.
enum class Lifecycle : int8_t { Unconfigured, Configured, Active, Error };

// ---- lift drive (CiA 402, cyclic synchronous position) -----------------------
struct LiftSetpoint {
  double position_m = 0.0;          // CSP target position [m]
  double velocity_mps = 0.0;        // velocity feed-forward [m/s]
  double acceleration_mps2 = 0.0;   // acceleration feed-forward [m/s^2]
};

struct LiftFeedback {
  int64_t t_us = 0;                 // when the drive sampled this (session clock) [us]
  bool fresh = false;               // new data since the previous read()
  double position_m = 0.0;          // measured position [m]
  double velocity_mps = 0.0;        // measured velocity [m/s]
  DriveState state = DriveState::NotReadyToSwitchOn;
  uint16_t statusword = 0;          // raw 0x6041
  uint16_t error_code = 0;          // last EMCY / 0x603F error code, 0 = none
  bool homed = false;               // position reference established
  bool heartbeat_ok = true;         // the node's heartbeat arrives within its timeout
};

class LiftDrive {
 public:
  virtual ~LiftDrive() = default;
  virtual std::string name() const = 0;
  virtual Lifecycle lifecycle() const = 0;
  virtual void configure() = 0;    // may block
  virtual void activate() = 0;     // may block; asks for operation enabled in CSP
  virtual void deactivate() = 0;   // may block; disables the drive (brake holds)
  virtual LiftFeedback read() = 0;                    // control thread
  virtual void write(const LiftSetpoint& setpoint) = 0;  // control thread
  virtual void quick_stop() = 0;   // control thread: controlword quick stop
  virtual void fault_reset() = 0;  // control thread: fault reset edge
};

// ---- treadmill drive (CiA 402, cyclic synchronous velocity) ------------------
struct TreadmillFeedback {
  int64_t t_us = 0;
  bool fresh = false;
  double speed_mps = 0.0;           // measured belt speed [m/s]
  DriveState state = DriveState::NotReadyToSwitchOn;
  uint16_t error_code = 0;
  bool heartbeat_ok = true;
};

class TreadmillDrive {
 public:
  virtual ~TreadmillDrive() = default;
  virtual std::string name() const = 0;
  virtual Lifecycle lifecycle() const = 0;
  virtual void configure() = 0;
  virtual void activate() = 0;
  virtual void deactivate() = 0;
  virtual TreadmillFeedback read() = 0;
  virtual void write(double speed_target_mps) = 0;  // belt speed target after the envelope
};

// ---- harness load cell -------------------------------------------------------
struct ForceReading {
  int64_t t_us = 0;
  bool fresh = false;
  double force_n = 0.0;             // support force, positive = harness carries load [N]
  int32_t raw_counts = 0;           // amplifier reading [ADC counts]
  int32_t status = 0;               // harness_force_t STATUS_* bits
};

class LoadCell {
 public:
  virtual ~LoadCell() = default;
  virtual std::string name() const = 0;
  virtual Lifecycle lifecycle() const = 0;
  virtual void configure() = 0;
  virtual void activate() = 0;
  virtual void deactivate() = 0;
  virtual ForceReading read() = 0;
};

}  // namespace bws::devices
