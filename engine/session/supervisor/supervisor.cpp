#include "session/supervisor/supervisor.hpp"

#include "bws/harness_force_t.hpp"
#include "core/clock.hpp"

#include <cmath>
#include <cstdlib>

namespace bws::supervisor {
namespace {

// Validated before any member is derived from it (throws bws::Error).
const DeviceConfig& validated(const DeviceConfig& c) {
  validate(c);
  return c;
}

bool in_fault(devices::DriveState s) {
  return s == devices::DriveState::Fault || s == devices::DriveState::FaultReactionActive;
}

SafeState higher(SafeState a, SafeState b) { return static_cast<int8_t>(a) >= static_cast<int8_t>(b) ? a : b; }

}  // namespace

Supervisor::Supervisor(const DeviceConfig& config)
    : config_(config), watched_(static_cast<int64_t>(std::llround(1e6 / validated(config_).control.rate_hz))) {
  const WatchdogConfig& w = config_.watchdogs;
  limits_ = Limits{seconds_to_us(w.imu_stale_s),     seconds_to_us(w.heartbeat_timeout_s), seconds_to_us(w.prediction_timeout_s),
                   seconds_to_us(w.script_timeout_s), seconds_to_us(w.console_timeout_s),   seconds_to_us(w.force_stale_s),
                   seconds_to_us(config_.load_cell.stuck_window_s)};
}

// Age of a time stamp in watched time (watched_time.hpp: the loop's own
// stalls are not the sensor's silence); kNever (or anything before the first
// tick) counts from the first tick.
int64_t Supervisor::age_us(int64_t t_us, int64_t last_us) const {
  return watched_.age_us(t_us, last_us > start_us_ ? last_us : start_us_);
}

void Supervisor::track_load_cell(const SupervisorInputs& in) {
  if (!in.force.fresh) return;
  force_fresh_us_ = in.t_us;
  const double f = in.force.force_n;
  if (!std::isfinite(f)) {  // a NaN never "equals" anything; the range watchdog reports it
    stuck_tracking_ = false;
    return;
  }
  if (!stuck_tracking_ || std::abs(f - stuck_reference_n_) > config_.load_cell.stuck_tolerance_n) {
    stuck_tracking_ = true;
    stuck_reference_n_ = f;
    stuck_since_us_ = in.t_us;
  }
}

void Supervisor::evaluate(const SupervisorInputs& in, FaultSet& now, std::array<FaultDetail, kNumFaults>& detail) {
  const int64_t t = in.t_us;
  auto stale = [&](Fault f, int64_t age, int64_t limit) {
    if (age <= limit) return;
    now.set(f, true);
    FaultDetail& d = detail[static_cast<int>(f)];
    d.age_s = static_cast<double>(age) * 1e-6;
    d.limit_s = static_cast<double>(limit) * 1e-6;
  };

  for (int s = 0; s < kNumSegments; ++s)
    stale(imu_stale_fault(static_cast<Segment>(s)), age_us(t, in.imu_last_sample_us[s]), limits_.imu_stale);

  // A cycle ended and neither an accepted nor a refused prediction followed it.
  const int64_t latest_prediction =
      in.last_prediction_us > in.last_refused_prediction_us ? in.last_prediction_us : in.last_refused_prediction_us;
  if (in.last_cycle_end_us != kNever && latest_prediction < in.last_cycle_end_us)
    stale(Fault::PredictionMissing, age_us(t, in.last_cycle_end_us), limits_.prediction);
  if (in.last_refused_prediction_us != kNever && in.last_refused_prediction_us > in.last_prediction_us)
    now.set(Fault::PredictionImplausible, true);

  auto drive = [&](Fault heartbeat, Fault fault, Fault error, bool heartbeat_ok, int64_t fresh_us,
                   devices::DriveState state, uint16_t error_code) {
    if (!heartbeat_ok) {
      now.set(heartbeat, true);
      detail[static_cast<int>(heartbeat)].code = 1;  // the drive's own heartbeat consumer said so
    }
    stale(heartbeat, age_us(t, fresh_us), limits_.heartbeat);
    FaultDetail d;
    d.code = error_code;
    d.drive_state = static_cast<int32_t>(state);
    if (in_fault(state)) {
      now.set(fault, true);
      detail[static_cast<int>(fault)] = d;
    } else if (error_code != 0) {
      now.set(error, true);
      detail[static_cast<int>(error)] = d;
    }
  };
  drive(Fault::LiftHeartbeatLost, Fault::LiftDriveFault, Fault::LiftDriveError, in.lift.heartbeat_ok, lift_fresh_us_,
        in.lift.state, in.lift.error_code);
  drive(Fault::TreadmillHeartbeatLost, Fault::TreadmillDriveFault, Fault::TreadmillDriveError,
        in.treadmill.heartbeat_ok, treadmill_fresh_us_, in.treadmill.state, in.treadmill.error_code);

  const LoadCellConfig& lc = config_.load_cell;
  const double f = in.force.force_n;
  // The stale bit is the driver's own "no fresh reading lately", on its clock;
  // silence is the stale watchdog's (below, in watched time), so a loop stall
  // that delayed the reading is not taken for a bad sensor.
  const int32_t flags = in.force.status & ~bws::harness_force_t::STATUS_STALE;
  if (flags != 0 || !std::isfinite(f) || f < lc.range_min_n || f > lc.range_max_n) {
    now.set(Fault::LoadCellRange, true);
    FaultDetail& d = detail[static_cast<int>(Fault::LoadCellRange)];
    d.reading = f;
    d.code = in.force.status;
  }
  stale(Fault::LoadCellStale, age_us(t, force_fresh_us_), limits_.force_stale);
  // Stuck counts only while fresh readings keep arriving (silence is "stale").
  if (stuck_tracking_ && force_fresh_us_ - stuck_since_us_ > limits_.stuck_window) {
    now.set(Fault::LoadCellStuck, true);
    FaultDetail& d = detail[static_cast<int>(Fault::LoadCellStuck)];
    d.age_s = static_cast<double>(force_fresh_us_ - stuck_since_us_) * 1e-6;
    d.limit_s = static_cast<double>(limits_.stuck_window) * 1e-6;
    d.reading = stuck_reference_n_;
  }

  if (in.script_error) now.set(Fault::ScriptError, true);
  stale(Fault::ScriptSilent, age_us(t, in.script_heartbeat_us), limits_.script);

  if (in.console_motion_active) {
    if (!in.console_connected) {
      now.set(Fault::ConsoleLost, true);
      detail[static_cast<int>(Fault::ConsoleLost)].code = 1;  // the link closed
    }
    stale(Fault::ConsoleLost, age_us(t, in.console_heartbeat_us), limits_.console);
  }

  if (in.bus_off) now.set(Fault::BusOff, true);
}

void Supervisor::emit(const Transition& tr) {
  if (!queue_.push(tr)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

void Supervisor::raise(int64_t t_us, Fault f, const FaultDetail& d) {
  Transition tr;
  tr.t_us = t_us;
  tr.from = state_;
  tr.to = higher(state_, state_for(f));
  tr.kind = TransitionKind::FaultRaised;
  tr.fault = f;
  tr.detail = d;
  if (tr.to != state_) state_reason_ = f;
  state_ = tr.to;
  emit(tr);
}

// Resume is explicit and all-or-nothing: it is refused while any cause is
// active, and always from stop (a quick-stopped drive needs a new session).
void Supervisor::handle_resume(const SupervisorInputs& in, const FaultSet& conditions) {
  if (!in.operator_resume || state_ == SafeState::Normal) return;
  Transition tr;
  tr.t_us = in.t_us;
  tr.from = state_;
  tr.to = state_;
  tr.kind = TransitionKind::ResumeRefused;
  if (state_ == SafeState::Stop) {
    tr.fault = state_reason_;
    emit(tr);
    return;
  }
  for (int i = 0; i < kNumFaults; ++i) {
    const Fault f = static_cast<Fault>(i);
    if (conditions.has(f) && f != Fault::OperatorPause) {
      tr.fault = f;
      emit(tr);
      return;
    }
  }
  if (in.operator_pause) {  // pause and resume in the same tick: the pause wins
    tr.fault = Fault::OperatorPause;
    emit(tr);
    return;
  }
  pause_latched_ = false;
  active_.set(Fault::OperatorPause, false);
  tr.to = SafeState::Normal;
  tr.kind = TransitionKind::Resumed;
  state_ = SafeState::Normal;
  emit(tr);
}

void Supervisor::tick(const SupervisorInputs& in) {
  if (!started_) {
    started_ = true;
    start_us_ = in.t_us;
  }
  last_t_us_ = in.t_us;
  watched_.tick(in.t_us);
  if (in.lift.fresh) lift_fresh_us_ = in.t_us;
  if (in.treadmill.fresh) treadmill_fresh_us_ = in.t_us;
  track_load_cell(in);

  FaultSet now;
  std::array<FaultDetail, kNumFaults> detail{};
  evaluate(in, now, detail);
  stop_latched_ = stop_latched_ || in.operator_stop;
  now.set(Fault::OperatorStop, stop_latched_);
  capture_latched_ = capture_latched_ || in.capture_lost;
  now.set(Fault::CaptureLost, capture_latched_);

  handle_resume(in, now);
  pause_latched_ = pause_latched_ || in.operator_pause;
  now.set(Fault::OperatorPause, pause_latched_);

  // Newly active faults, most severe first, so the first transition of a tick
  // is the one that decides the state. Almost every tick has none: skip the
  // table walk then (1000 ticks a second, and a replay runs millions).
  if ((now.bits() & ~active_.bits()) != 0) {
    for (int level = static_cast<int>(SafeState::Stop); level > static_cast<int>(SafeState::Normal); --level) {
      for (int i = 0; i < kNumFaults; ++i) {
        const Fault f = static_cast<Fault>(i);
        if (static_cast<int>(state_for(f)) == level && now.has(f) && !active_.has(f)) raise(in.t_us, f, detail[i]);
      }
    }
  }
  active_ = now;
}

StateSnapshot Supervisor::snapshot() const {
  StateSnapshot s;
  s.t_us = last_t_us_;
  s.state = state_;
  s.has_reason = state_ != SafeState::Normal;
  s.reason = state_reason_;
  s.active = active_;
  return s;
}

}  // namespace bws::supervisor
