#pragma once
// The safety envelope (DESIGN.md §6): the ONE place every lift and treadmill
// command passes through before it reaches a drive.
//
// Inputs per control tick:  a requested lift state (z, ż, z̈) from the
//   controller, the measured harness force, whether a patient is attached;
//   a requested treadmill belt speed.
// Outputs per control tick: a commanded lift state that satisfies every limit
//   of bws::DeviceConfig at every tick, the lift_command_t LIMIT_* bits of the
//   limits that acted, and a treadmill speed within [0, max] and its
//   acceleration bound.
//
// How: the commanded lift state is the exact integral of a jerk that is
// constant over a tick, so position, velocity and acceleration are always
// mutually consistent. Each tick the envelope picks the jerk that tracks the
// request, restricted to the interval of jerks whose successor state is
// (1) within the jerk and acceleration bounds, (2) able to bring its
// acceleration to zero without passing the speed limit, and (3) able to stop,
// time-optimally under the acceleration and jerk bounds, inside the position
// range (braking check), and (4) not speeding up in a direction the
// harness-force band freezes (force above force_max: up; below force_min with
// a patient attached: down). A state already past a bound (reset outside the
// range) may not make it worse and is tracked back. The successor's checks
// are monotone in the jerk, so the interval ends are found by bisection. A
// request with NaN/inf is refused: the envelope brakes to rest from its last
// safe state and reports it.
//
// Control thread: no allocation, no exceptions, no formatting.

#include "core/device_config.hpp"
#include "motion/braking.hpp"

#include <cstdint>

namespace bws::motion {

// Gains of the jerk-level tracking inside the envelope: a cascade position ->
// velocity -> acceleration -> jerk with the request's velocity, acceleration
// and (differenced) jerk as feed-forward. The defaults put the linear error
// dynamics' three poles together at -40 rad/s (k_a = 3w, k_v = w, k_p = w/3):
// no overshoot in the linear range, a 0.1 m step overshoots 0.8 mm.
struct EnvelopeTracking {
  double position_gain = 40.0 / 3.0;  // [1/s]
  double velocity_gain = 40.0;        // [1/s]
  double acceleration_gain = 120.0;   // [1/s]
  // Large errors are closed with square-root laws that use this fraction of
  // the acceleration (position level) and jerk (velocity level) bounds, so a
  // step request approaches with little overshoot.
  double approach_fraction = 0.5;
  // Kept inside the hard limits by the braking checks; absorbs the
  // discretisation of the continuous-time braking profile (<< J dt^3 per tick).
  double position_margin_m = 1e-4;
  double speed_margin_mps = 1e-4;
};

// The limits a session may narrow. Acceleration and jerk are not among them:
// the braking check relies on the device's full acceleration and jerk, and a
// lower jerk bound imposed on a hard-accelerating lift could force it past
// the device's speed limit.
struct OperatingLimits {
  double position_min_m = 0.0;
  double position_max_m = 0.0;
  double speed_max_mps = 0.0;
  double treadmill_speed_max_mps = 0.0;
  double treadmill_accel_max_mps2 = 0.0;
};

struct LiftRequest {
  double position_m = 0.0;
  double velocity_mps = 0.0;
  double acceleration_mps2 = 0.0;
};

struct LiftEnvelopeResult {
  MotionState commanded;   // what the drive gets
  double jerk_mps3 = 0.0;  // jerk applied over this tick
  int32_t limited = 0;     // lift_command_t LIMIT_* bits that acted
  bool refused = false;    // the request held NaN/inf and was replaced by braking to rest
  const char* refusal = nullptr;  // static text naming the bad field, nullptr when accepted
};

struct TreadmillEnvelopeResult {
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;  // commanded acceleration this tick
  int32_t limited = 0;      // lift_command_t::LIMIT_SPEED / LIMIT_ACCEL
  bool refused = false;
  const char* refusal = nullptr;
};

class SafetyEnvelope {
 public:
  // Throws bws::Error naming the field if the config or the period is invalid.
  SafetyEnvelope(const DeviceConfig& config, double period_s, const EnvelopeTracking& tracking = {});

  // Narrower operating limits asked for by a protocol or the console: they
  // can ask for less, never more (DESIGN.md §6). Throws bws::Error naming the
  // field if a value is above (position_min_m: below) the device limit, not
  // finite or leaves no range. A lift outside the new range or above the new
  // speed is brought back at the device's acceleration and jerk bounds.
  // Not for the control thread.
  void restrict_limits(const OperatingLimits& limits);
  void clear_restriction();  // back to the device limits
  OperatingLimits operating_limits() const;
  const LiftLimits& device_lift_limits() const { return device_lift_; }

  // Starts from a measured state (lift at rest where it stands, usually).
  // A state outside the limits is accepted; the envelope then brakes it.
  void reset(const MotionState& lift, double treadmill_speed_mps = 0.0);

  // One tick of the lift. force_valid = the load-cell reading is usable.
  LiftEnvelopeResult lift(const LiftRequest& request, double force_n, bool force_valid,
                          bool patient_attached);
  // One tick of the treadmill.
  TreadmillEnvelopeResult treadmill(double requested_speed_mps);

  const MotionState& lift_state() const { return state_; }
  double treadmill_speed() const { return belt_speed_; }
  double period_s() const { return dt_; }
  const LiftLimits& lift_limits() const { return lift_; }  // in force
  const HarnessConfig& harness() const { return harness_; }
  const TreadmillLimits& treadmill_limits() const { return belt_; }
  uint64_t refused_count() const { return refused_; }

 private:
  // This tick's bounds on the successor state: the braking-check positions,
  // the velocity extents, and the directions the harness-force band freezes
  // (a frozen direction may not grow its velocity extent).
  struct TickBounds {
    bool freeze_up = false, freeze_down = false;
    double up_extent = 0.0, down_extent = 0.0;  // of the current state
    double z_top = 0.0, z_bottom = 0.0;         // stopping positions allowed
    double v_top = 0.0, v_bottom = 0.0;         // velocity extents allowed
  };
  TickBounds tick_bounds(bool freeze_up, bool freeze_down) const;
  // Amount by which the successor of jerk j violates the upward (resp.
  // downward) bounds; <= 0 means allowed. Monotone increasing (resp.
  // decreasing) in j, which the bisection relies on.
  double upward_excess(double j, const TickBounds& b) const;
  double downward_excess(double j, const TickBounds& b) const;
  int32_t upward_cause(double j, const TickBounds& b) const;  // LIMIT_* bits of the violated ones
  int32_t downward_cause(double j, const TickBounds& b) const;
  LiftRequest clip_request(const LiftRequest& request, const TickBounds& bounds, int32_t& limited) const;
  double tracking_jerk(const LiftRequest& r, double jerk_ff) const;
  double admissible_jerk(double j_des, const TickBounds& bounds, int32_t& limited) const;

  LiftLimits device_lift_;        // from the DeviceConfig, never exceeded
  TreadmillLimits device_belt_;
  LiftLimits lift_;               // in force: the device's or a restriction
  HarnessConfig harness_;
  TreadmillLimits belt_;
  EnvelopeTracking tracking_;
  double dt_;
  MotionState state_;
  double last_request_accel_ = 0.0;
  bool have_last_request_ = false;
  double belt_speed_ = 0.0;
  uint64_t refused_ = 0;
};

}  // namespace bws::motion
