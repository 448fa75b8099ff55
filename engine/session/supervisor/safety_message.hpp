#pragma once
// Turning supervisor records into BWS_SAFETY messages. Called OFF the control
// thread (by the publisher): these functions allocate and format strings.
//
// Every message carries the envelope limits in force (from the DeviceConfig)
// and a human text such as "IMU thigh_l stale for 62 ms (limit 50 ms)".

#include "bws/safety_state_t.hpp"
#include "core/device_config.hpp"
#include "session/supervisor/supervisor.hpp"

#include <cstdint>
#include <string>

namespace bws::supervisor {

// What a watchdog saw, in words: "IMU thigh_l stale for 62 ms (limit 50 ms)".
std::string fault_text(Fault fault, const FaultDetail& detail, const DeviceConfig& config);

// One transition as published on BWS_SAFETY (state = to, previous_state = from).
bws::safety_state_t format_transition(const Transition& transition, const DeviceConfig& config);

// The periodic state message: the state, the fault that brought it there, and
// the faults still active ("hold after lift heartbeat lost; active: none, resume allowed").
bws::safety_state_t format_state(const StateSnapshot& snapshot, const DeviceConfig& config);

// The envelope started or stopped limiting commands (runtime requests beyond
// the device limits are clipped, never passed on): cause CAUSE_ENVELOPE, text
// such as "envelope limiting lift speed, acceleration; treadmill none" or
// "envelope no longer limiting". Bits are lift_command_t LIMIT_*.
bws::safety_state_t format_envelope_clip(int64_t t_us, SafeState state, int32_t lift_limited, int32_t treadmill_limited,
                                         const DeviceConfig& config);

// A session request (protocol script, console) that the envelope clipped or
// refused: cause CAUSE_ENVELOPE, the state unchanged, text as given, e.g.
// "protocol request clipped: bws.lift.set_support_ratio 0.9 -> 0.8 (force_max_n 600 N)".
bws::safety_state_t format_request_clip(int64_t t_us, SafeState state, const std::string& text,
                                        const DeviceConfig& config);

// When the periodic state message is due, on absolute deadlines (start + k / rate),
// so it neither drifts nor bursts after a pause in the loop.
class StateReportSchedule {
 public:
  explicit StateReportSchedule(double rate_hz);  // throws bws::Error unless 0 < rate_hz
  // True at most once per period; call every tick (no allocation).
  bool due(int64_t t_us);

 private:
  int64_t period_us_;
  int64_t next_us_ = 0;
  bool started_ = false;
};

}  // namespace bws::supervisor
