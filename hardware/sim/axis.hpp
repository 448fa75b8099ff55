#pragma once
// The simulated power stage and mechanics of one drive axis, as a drive's
// firmware sees them. The simulated plant (hardware/sim/plant.hpp) implements
// these; a simulated CiA 402 drive node (hardware/canopen/cia402) sits on the CAN
// bus in front of one and runs the drive's state machine. Called from the thread
// that steps the simulation; none of these block or allocate.

#include <cstdint>

namespace bws::sim {

// The lift: cyclic synchronous position.
class PositionAxis {
 public:
  virtual ~PositionAxis() = default;
  // Power stage on. Off: the brake holds the axis where it is.
  virtual void set_enabled(bool on) = 0;
  virtual bool enabled() const = 0;
  // Position target for the drive's own servo loop [m], with velocity feed-forward [m/s].
  virtual void set_target(double position_m, double velocity_ff_mps) = 0;
  virtual double position_m() const = 0;    // encoder [m]
  virtual double velocity_mps() const = 0;   // [m/s]
  // 0 = healthy; otherwise a CiA 402 / EMCY error code (e.g. 0x2310 over-current,
  // 0x8611 following error). A fault disables the power stage (brake holds).
  virtual uint16_t fault_code() const = 0;
  virtual void clear_fault() = 0;            // succeeds only if the cause is gone
};

// The treadmill belt: cyclic synchronous velocity.
class VelocityAxis {
 public:
  virtual ~VelocityAxis() = default;
  virtual void set_enabled(bool on) = 0;
  virtual bool enabled() const = 0;
  virtual void set_target_velocity(double speed_mps) = 0;
  virtual double velocity_mps() const = 0;
  virtual uint16_t fault_code() const = 0;
  virtual void clear_fault() = 0;
};

}  // namespace bws::sim
