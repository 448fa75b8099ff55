#include "session/replay/recorded_requests.hpp"

#include "core/clock.hpp"
#include "core/error.hpp"

#include <cmath>

namespace bws::replay {
namespace {

bool starts_with(const std::string& s, const char* prefix, std::string* rest) {
  const std::string p(prefix);
  if (s.compare(0, p.size(), p) != 0) return false;
  *rest = s.substr(p.size());
  return true;
}

}  // namespace

RecordedRequests::RecordedRequests(RecordedLog& log, const nlohmann::json& recorded_segments) : log_(log) {
  if (!recorded_segments.is_array()) return;
  segments_from_manifest_ = true;
  for (const auto& s : recorded_segments) {
    if (!s.is_object() || !s.contains("name") || !s["name"].is_string() || !s.contains("start_s") ||
        !s["start_s"].is_number() || !s.contains("end_s") || !s["end_s"].is_number())
      throw Error("replay: manifest segments: each entry needs name, start_s and end_s, got " + s.dump());
    segments_.push_back({s["name"].get<std::string>(), seconds_to_us(s["start_s"].get<double>()), seconds_to_us(s["end_s"].get<double>())});
  }
}

void RecordedRequests::on_sample(session::SessionControl& session) {
  const int64_t now = session.now_us();
  log_.fill_until(now);
  // The recorded end is read ahead of its time: the session then knows where to stop.
  if (last_tick_us_ < 0 && !log_.protocol.empty() && log_.protocol.back().kind == protocol_event_t::KIND_SESSION_END)
    last_tick_us_ = log_.protocol.back().utime;
  session::LiftSession* lift = session.lift();
  while (!log_.request.empty() && log_.request.front().utime <= now) {
    have_requests_ = true;
    if (lift) apply_request(*lift, log_.request.front());
    log_.request.pop_front();
  }
  while (!log_.gains.empty() && log_.gains.front().utime <= now) {
    if (lift) apply_gains(*lift, log_.gains.front());
    log_.gains.pop_front();
  }
  while (!log_.lift_command.empty() && log_.lift_command.front().utime <= now) {
    if (lift && !have_requests_) infer_from_command(*lift, log_.lift_command.front());
    log_.lift_command.pop_front();
  }
  if (lift && !have_requests_) {
    if (const treadmill_t* belt = RecordedLog::latest_due(log_.treadmill, now)) {
      if (belt->running && belt->commanded_speed_mps != belt_mps_) {
        belt_mps_ = belt->commanded_speed_mps;
        lift->set_belt_speed(belt_mps_);
      }
    }
  }
  // The recorded order: a segment closes before the next phase starts, and
  // opens after its phase has started.
  if (segments_from_manifest_) stop_segment_if_due(session, now);
  while (!log_.protocol.empty() && log_.protocol.front().utime <= now) {
    replay_protocol(session, log_.protocol.front());
    log_.protocol.pop_front();
  }
  if (segments_from_manifest_) start_segment_if_due(session, now);
}

void RecordedRequests::apply_request(session::LiftSession& lift, const session_request_t& r) {
  lift.set_strategy(session::strategy_of_request(r.strategy));
  lift.set_support_ratio(r.support_ratio);
  lift.set_beta(r.beta);
  lift.set_height_offset(r.height_offset_m);
  lift.set_belt_speed(r.belt_speed_mps);
}

void RecordedRequests::apply_gains(session::LiftSession& lift, const controller_gains_t& g) {
  try {
    lift.set_gains(session::with_recorded_gains(lift.loop().controller().gains(), g));
  } catch (const Error& e) {
    throw Error(log_.path() + ": the gains recorded at " + std::to_string(static_cast<double>(g.utime) * 1e-6) +
                " s (BWS_GAINS) are refused: " + e.what());
  }
}

// Only the tracking modes stand for requests; planned moves, hold and quick
// stop were the recorded session's own reactions, which the replay makes itself.
void RecordedRequests::infer_from_command(session::LiftSession& lift, const lift_command_t& cmd) {
  using C = lift_command_t;
  if (cmd.mode != C::MODE_CONSTANT_FORCE && cmd.mode != C::MODE_VCHA && cmd.mode != C::MODE_BLEND) return;
  if (cmd.mode != mode_) {
    mode_ = cmd.mode;
    lift.set_strategy(cmd.mode == C::MODE_CONSTANT_FORCE ? session::Strategy::ConstantBws
                      : cmd.mode == C::MODE_VCHA         ? session::Strategy::Vcha
                                                          : session::Strategy::Blend);
  }
  if (cmd.support_ratio != support_ratio_ && cmd.support_ratio >= 0.0 && cmd.support_ratio <= 1.0) {
    support_ratio_ = cmd.support_ratio;
    lift.set_support_ratio(cmd.support_ratio);
  }
  if (cmd.mode == C::MODE_BLEND && cmd.beta != beta_ && cmd.beta >= 0.0 && cmd.beta <= 1.0) {
    beta_ = cmd.beta;
    lift.set_beta(cmd.beta);
  }
}

void RecordedRequests::replay_protocol(session::SessionControl& session, const protocol_event_t& e) {
  using P = protocol_event_t;
  // The session makes these itself: the calibration milestones, the rest and its end.
  // (Logs from before the rest mark finish at the session's end.)
  if (e.kind == P::KIND_SESSION_END || (e.kind == P::KIND_MARK && e.text == session::kSessionRestMark)) {
    finished_ = true;
    return;
  }
  if ((e.kind == P::KIND_PHASE_END && e.phase == "calibration") || (e.kind == P::KIND_PHASE_START && e.phase == "walking"))
    return;
  std::string name;
  if (e.kind == P::KIND_MARK && starts_with(e.text, "capture start ", &name)) {
    if (!segments_from_manifest_) session.capture_start(name);
    return;
  }
  if (e.kind == P::KIND_MARK && starts_with(e.text, "capture stop ", &name)) {
    if (!segments_from_manifest_) session.capture_stop();
    return;
  }
  session.protocol_event(e.kind, e.phase, e.text);
}

void RecordedRequests::stop_segment_if_due(session::SessionControl& session, int64_t now_us) {
  if (in_segment_ && now_us >= segments_[next_segment_].end_us) {
    session.capture_stop();
    in_segment_ = false;
    ++next_segment_;
  }
}

void RecordedRequests::start_segment_if_due(session::SessionControl& session, int64_t now_us) {
  if (!in_segment_ && next_segment_ < segments_.size() && now_us >= segments_[next_segment_].start_us) {
    session.capture_start(segments_[next_segment_].name);
    in_segment_ = true;
  }
}

}  // namespace bws::replay
