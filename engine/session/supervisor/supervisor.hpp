#pragma once
// The safety supervisor (DESIGN.md §6, docs/safety.md): every control tick it
// evaluates all watchdogs against the limits of the DeviceConfig and moves the
// session to the safe state the fault -> state table demands.
//
// Inputs  (per tick, SupervisorInputs): the session time, the latest lift /
//         treadmill / load-cell feedback, the last sample time of each IMU,
//         gait-cycle and prediction times, protocol-host health, console link,
//         CAN bus state and the operator's stop / pause / resume requests.
// Outputs: state() (normal < degrade < hold < stop), the set of active
//         faults, and a fixed-capacity queue of Transition records that a
//         publisher thread drains (pop_transition) and formats into
//         bws::safety_state_t (safety_message.hpp), off the control thread.
//
// Rules: the supervisor escalates on its own and never de-escalates; only an
// explicit resume brings hold/degrade back to normal, and only when no cause
// is active. Stop is final for the session. tick() does not allocate, block,
// throw or format strings.

#include "core/device_config.hpp"
#include "core/devices.hpp"
#include "core/types.hpp"
#include "session/supervisor/faults.hpp"
#include "core/spsc_ring.hpp"
#include "session/supervisor/watched_time.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <limits>

namespace bws::supervisor {

// "Never happened" for the *_us time stamps below.
inline constexpr int64_t kNever = std::numeric_limits<int64_t>::min();

// Plain data, filled by the loop every tick. Times are session time [us].
// A time stamp that is kNever is measured from the supervisor's first tick, so
// a sensor that never reports trips its watchdog after one timeout.
struct SupervisorInputs {
  int64_t t_us = 0;

  devices::LiftFeedback lift;
  devices::TreadmillFeedback treadmill;
  devices::ForceReading force;

  std::array<int64_t, kNumSegments> imu_last_sample_us{kNever, kNever, kNever, kNever, kNever};  // by bws::Segment

  int64_t last_cycle_end_us = kNever;            // end of the latest gait cycle of the predicted leg
  int64_t last_prediction_us = kNever;           // latest prediction accepted by the plausibility check
  int64_t last_refused_prediction_us = kNever;   // latest prediction refused as implausible

  bool script_error = false;                     // the protocol host reports a script error
  int64_t script_heartbeat_us = kNever;          // protocol host's latest heartbeat

  bool console_connected = false;
  int64_t console_heartbeat_us = kNever;
  bool console_motion_active = false;            // a console-commanded motion is running

  bool bus_off = false;                          // CAN controller bus-off

  bool operator_stop = false;                    // requests, as of this tick
  bool operator_pause = false;                   // also set by the loop on SIGINT/SIGTERM (shutdown.hpp)
  bool operator_resume = false;
  bool capture_lost = false;                     // the session's capture failed (latched)
};

enum class TransitionKind : uint8_t {
  FaultRaised,    // a fault became active; to = max(from, its state) (to == from if already there)
  Resumed,        // explicit resume accepted: to = normal
  ResumeRefused,  // explicit resume refused; fault = a cause still active (or the one that stopped)
};

// What a watchdog measured when it fired, for the human text.
struct FaultDetail {
  double age_s = 0;       // how old the data was / how long the condition lasted [s]
  double limit_s = 0;     // the configured timeout or window [s]
  double reading = 0;     // load-cell force [N] where relevant
  int32_t code = 0;       // drive error code, load-cell status bits, heartbeat flag
  int32_t drive_state = 0;  // devices::DriveState where relevant
};

struct Transition {
  int64_t t_us = 0;
  SafeState from = SafeState::Normal;
  SafeState to = SafeState::Normal;
  TransitionKind kind = TransitionKind::FaultRaised;
  Fault fault = Fault::OperatorPause;  // unused for Resumed
  FaultDetail detail;
};

// A copy of the supervisor's state for the periodic BWS_SAFETY message.
struct StateSnapshot {
  int64_t t_us = 0;
  SafeState state = SafeState::Normal;
  bool has_reason = false;  // false in normal
  Fault reason = Fault::OperatorPause;  // the fault that brought the state to its level
  FaultSet active;
};

class Supervisor {
 public:
  static constexpr std::size_t kQueueCapacity = 128;

  // Validates the config (throws bws::Error) and keeps a copy: the supervisor owns the limits.
  explicit Supervisor(const DeviceConfig& config);

  // Control thread, once per tick. Does not allocate, block, throw or format.
  void tick(const SupervisorInputs& in);

  // Control thread (other threads get a copy of snapshot() from the loop).
  SafeState state() const { return state_; }
  const FaultSet& active() const { return active_; }
  StateSnapshot snapshot() const;
  const DeviceConfig& config() const { return config_; }
  // The control loop's own stalls (watched_time.hpp): ticks more than two
  // periods apart, their count, and the longest gap between ticks [us].
  long loop_stalls() const { return watched_.stalls(); }
  int64_t longest_tick_gap_us() const { return watched_.longest_gap_us(); }

  // Publisher thread (single consumer): the next transition, oldest first.
  bool pop_transition(Transition& out) { return queue_.pop(out); }
  // Transitions lost because the queue was full (the state message still carries the state).
  uint64_t dropped_transitions() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  struct Limits {  // the config's timeouts in microseconds, converted once
    int64_t imu_stale, heartbeat, prediction, script, console, force_stale, stuck_window;
  };

  int64_t age_us(int64_t t_us, int64_t last_us) const;
  void evaluate(const SupervisorInputs& in, FaultSet& now, std::array<FaultDetail, kNumFaults>& detail);
  void track_load_cell(const SupervisorInputs& in);
  void handle_resume(const SupervisorInputs& in, const FaultSet& conditions);
  void raise(int64_t t_us, Fault f, const FaultDetail& d);
  void emit(const Transition& t);

  DeviceConfig config_;
  Limits limits_;
  WatchedTime watched_;
  SafeState state_ = SafeState::Normal;
  Fault state_reason_ = Fault::OperatorPause;
  bool started_ = false;
  int64_t start_us_ = 0;
  int64_t last_t_us_ = 0;
  FaultSet active_;
  bool pause_latched_ = false;
  bool stop_latched_ = false;
  bool capture_latched_ = false;  // capture lost: never clears
  int64_t lift_fresh_us_ = kNever;
  int64_t treadmill_fresh_us_ = kNever;
  int64_t force_fresh_us_ = kNever;
  bool stuck_tracking_ = false;
  double stuck_reference_n_ = 0;  // the value the load cell has held since stuck_since_us_
  int64_t stuck_since_us_ = 0;
  SpscRing<Transition, kQueueCapacity> queue_;
  std::atomic<uint64_t> dropped_{0};
};

}  // namespace bws::supervisor
