#include "session/supervisor/safety_message.hpp"

#include "bws/harness_force_t.hpp"
#include "bws/lift_command_t.hpp"

#include "core/error.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace bws::supervisor {
namespace {

std::string printf_text(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string printf_text(const char* format, ...) {
  char buf[256];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

long ms(double s) { return std::lround(s * 1e3); }

const char* drive_state_text(int32_t s) { return devices::drive_state_name(static_cast<devices::DriveState>(s)); }

std::string silent_text(const char* what, const FaultDetail& d) {
  return printf_text("%s for %ld ms (limit %ld ms)", what, ms(d.age_s), ms(d.limit_s));
}

std::string heartbeat_text(const char* device, const FaultDetail& d) {
  if (d.code != 0) return printf_text("%s heartbeat lost (heartbeat consumer timeout)", device);
  return silent_text((std::string(device) + " sent no fresh feedback").c_str(), d);
}

std::string drive_text(const char* device, bool fault, const FaultDetail& d) {
  return printf_text("%s drive %s (state: %s, error code 0x%04X)", device, fault ? "in fault" : "reports an error",
                     drive_state_text(d.drive_state), static_cast<unsigned>(d.code));
}

void fill_limits(bws::safety_state_t& m, const DeviceConfig& c) {
  m.position_min_m = c.lift.position_min_m;
  m.position_max_m = c.lift.position_max_m;
  m.speed_max_mps = c.lift.speed_max_mps;
  m.accel_max_mps2 = c.lift.accel_max_mps2;
  m.jerk_max_mps3 = c.lift.jerk_max_mps3;
  m.force_min_n = c.harness.force_min_n;
  m.force_max_n = c.harness.force_max_n;
  m.treadmill_speed_max_mps = c.treadmill.speed_max_mps;
  m.treadmill_accel_max_mps2 = c.treadmill.accel_max_mps2;
}

}  // namespace

// A reading outside the range names the range; one inside it that the sensor
// itself flagged (over range, stale, ...) names the flags instead.
std::string load_cell_text(const FaultDetail& d, const LoadCellConfig& lc) {
  const auto code = static_cast<unsigned>(d.code);
  if (code == 0 || !std::isfinite(d.reading) || d.reading < lc.range_min_n || d.reading > lc.range_max_n)
    return printf_text("load cell reading %.1f N outside its range [%g, %g] N (status 0x%X)", d.reading,
                       lc.range_min_n, lc.range_max_n, code);
  using msg = bws::harness_force_t;
  const std::pair<unsigned, const char*> names[] = {{msg::STATUS_OVER_RANGE, "over range"},
                                                    {msg::STATUS_UNDER_RANGE, "under range"},
                                                    {msg::STATUS_STALE, "stale"},
                                                    {msg::STATUS_NAN, "not a number"}};
  std::string flags;
  unsigned rest = code;
  for (const auto& [bit, name] : names) {
    if (!(code & bit)) continue;
    flags += (flags.empty() ? "" : ", ") + std::string(name);
    rest &= ~bit;
  }
  if (rest) flags += (flags.empty() ? "" : ", ") + printf_text("unknown bits 0x%X", rest);
  return printf_text("load cell reading %.1f N flagged by the sensor: %s (status 0x%X)", d.reading, flags.c_str(),
                     code);
}

std::string fault_text(Fault fault, const FaultDetail& d, const DeviceConfig& config) {
  if (is_imu_fault(fault))
    return silent_text((std::string("IMU ") + segment_name(imu_segment(fault)) + " stale").c_str(), d);
  switch (fault) {
    case Fault::PredictionMissing:
      return printf_text("no CoM prediction %ld ms after the gait cycle ended (limit %ld ms)", ms(d.age_s), ms(d.limit_s));
    case Fault::PredictionImplausible: return "CoM prediction refused as implausible";
    case Fault::LiftHeartbeatLost: return heartbeat_text("lift", d);
    case Fault::TreadmillHeartbeatLost: return heartbeat_text("treadmill", d);
    case Fault::LiftDriveFault: return drive_text("lift", true, d);
    case Fault::TreadmillDriveFault: return drive_text("treadmill", true, d);
    case Fault::LiftDriveError: return drive_text("lift", false, d);
    case Fault::TreadmillDriveError: return drive_text("treadmill", false, d);
    case Fault::LoadCellRange: return load_cell_text(d, config.load_cell);
    case Fault::LoadCellStale: return silent_text("load cell sent no fresh reading", d);
    case Fault::LoadCellStuck:
      return printf_text("load cell stuck at %.1f N for %ld ms (window %ld ms)", d.reading, ms(d.age_s), ms(d.limit_s));
    case Fault::ScriptError: return "protocol script error (see BWS_PROTOCOL for file and line)";
    case Fault::ScriptSilent: return silent_text("protocol host silent", d);
    case Fault::ConsoleLost:
      if (d.code != 0) return "console disconnected during a console-commanded motion";
      return silent_text("console link silent during a console-commanded motion", d);
    case Fault::BusOff: return "CAN bus-off";
    case Fault::OperatorPause: return "operator pause";
    case Fault::OperatorStop: return "operator stop";
    case Fault::CaptureLost: return "capture lost: the session can no longer be recorded";
    default: break;
  }
  return fault_name(fault);
}

bws::safety_state_t format_transition(const Transition& tr, const DeviceConfig& config) {
  bws::safety_state_t m{};
  m.utime = tr.t_us;
  m.state = static_cast<int8_t>(tr.to);
  m.previous_state = static_cast<int8_t>(tr.from);
  fill_limits(m, config);
  switch (tr.kind) {
    case TransitionKind::FaultRaised:
      m.cause = cause_for(tr.fault);
      m.text = fault_text(tr.fault, tr.detail, config);
      break;
    case TransitionKind::Resumed:
      m.cause = bws::safety_state_t::CAUSE_OPERATOR;
      m.text = std::string("operator resume: ") + safe_state_name(tr.from) + " -> normal";
      break;
    case TransitionKind::ResumeRefused:
      m.cause = cause_for(tr.fault);
      m.text = tr.from == SafeState::Stop
                   ? std::string("resume refused: stop is final for the session (stopped by ") + fault_name(tr.fault) + ")"
                   : std::string("resume refused: ") + fault_name(tr.fault) + " still active";
      break;
  }
  return m;
}

namespace {
std::string limit_names(int32_t bits) {
  using L = bws::lift_command_t;
  static constexpr struct {
    int32_t bit;
    const char* name;
  } kNames[] = {{L::LIMIT_POSITION, "position"}, {L::LIMIT_SPEED, "speed"}, {L::LIMIT_ACCEL, "acceleration"},
                {L::LIMIT_JERK, "jerk"}, {L::LIMIT_FORCE, "harness force"}};
  std::string out;
  for (const auto& n : kNames) {
    if (!(bits & n.bit)) continue;
    out += out.empty() ? "" : ", ";
    out += n.name;
  }
  return out.empty() ? "none" : out;
}
}  // namespace

bws::safety_state_t format_envelope_clip(int64_t t_us, SafeState state, int32_t lift_limited, int32_t treadmill_limited,
                                         const DeviceConfig& config) {
  return format_request_clip(t_us, state,
                             lift_limited == 0 && treadmill_limited == 0
                                 ? "envelope no longer limiting"
                                 : "envelope limiting lift " + limit_names(lift_limited) + "; treadmill " +
                                       limit_names(treadmill_limited),
                             config);
}

bws::safety_state_t format_request_clip(int64_t t_us, SafeState state, const std::string& text,
                                        const DeviceConfig& config) {
  bws::safety_state_t m{};
  m.utime = t_us;
  m.state = m.previous_state = static_cast<int8_t>(state);
  m.cause = bws::safety_state_t::CAUSE_ENVELOPE;
  fill_limits(m, config);
  m.text = text;
  return m;
}

bws::safety_state_t format_state(const StateSnapshot& s, const DeviceConfig& config) {
  bws::safety_state_t m{};
  m.utime = s.t_us;
  m.state = static_cast<int8_t>(s.state);
  m.previous_state = m.state;
  fill_limits(m, config);
  m.cause = s.has_reason ? cause_for(s.reason) : bws::safety_state_t::CAUSE_NONE;
  std::string active;
  for (int i = 0; i < kNumFaults; ++i) {
    const Fault f = static_cast<Fault>(i);
    if (!s.active.has(f)) continue;
    active += active.empty() ? "" : ", ";
    active += fault_name(f);
  }
  m.text = safe_state_name(s.state);
  if (s.has_reason) m.text += std::string(" after ") + fault_name(s.reason);
  if (s.state == SafeState::Normal) {
    if (!active.empty()) m.text += "; active: " + active;  // cannot happen: any fault escalates
  } else if (active.empty()) {
    m.text += s.state == SafeState::Stop ? "; active: none (stop is final)" : "; active: none, resume allowed";
  } else {
    m.text += "; active: " + active;
  }
  return m;
}

StateReportSchedule::StateReportSchedule(double rate_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz))
    throw Error("state report rate " + std::to_string(rate_hz) + " Hz must be positive");
  period_us_ = std::llround(1e6 / rate_hz);
  if (period_us_ < 1) throw Error("state report rate " + std::to_string(rate_hz) + " Hz is above 1 MHz");
}

bool StateReportSchedule::due(int64_t t_us) {
  if (!started_) {
    started_ = true;
    next_us_ = t_us + period_us_;
    return true;  // report the state at once
  }
  if (t_us < next_us_) return false;
  // Next deadline on the original grid, strictly in the future.
  next_us_ += ((t_us - next_us_) / period_us_ + 1) * period_us_;
  return true;
}

}  // namespace bws::supervisor
