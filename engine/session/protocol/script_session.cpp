#include "session/protocol/script_session.hpp"

#include "bws/protocol_event_t.hpp"
#include "core/error.hpp"
#include "core/rotation.hpp"
#include "session/supervisor/faults.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bws::session {
namespace {

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

const char* side_word(Side s) { return s == Side::Right ? "right" : "left"; }

SessionHostOptions host_options(const ScriptSessionOptions& o) {
  SessionHostOptions h;
  h.source = "protocol";
  h.protocol = o.protocol_path;
  h.subject = o.subject;
  h.clinic = o.clinic;
  return h;
}

}  // namespace

ScriptSession::ScriptSession(ScriptSessionOptions options) : options_(std::move(options)), host_(host_options(options_)) {}
ScriptSession::~ScriptSession() = default;

// ---------------------------------------------------------------- driver

void ScriptSession::start(SessionControl& s) {
  session_ = &s;
  host_.attach(s);
  lua::SandboxOptions sb = options_.sandbox;
  sb.seed = s.seed();
  sb.print = [this](const std::string& line) { host_.log(line); };
  lua::ScriptHost& host = host_;
  runner_ = std::make_unique<lua::ProtocolRunner>(host, sb);
  steps_every_ = std::max(1, static_cast<int>(std::lround(100.0 / kStepHz)));
  if (LiftSession* l = s.lift()) {
    l->watch_script();
    l->script_heartbeat(s.now_us(), true);
  }
  // Loaded now, so that a script that does not even load stops the session
  // before the subject walks; its main chunk starts after the standing
  // calibration (begin()).
  runner_->start(options_.protocol_path);
  check_health();
}

bool ScriptSession::ready_to_begin(SessionControl& s) const {
  // Homing, pretension and the 3 s standing calibration come first: the
  // protocol's phases start when the subject starts walking.
  if (LiftSession* l = s.lift()) return l->walking();
  return s.angles() != nullptr;
}

void ScriptSession::on_sample(SessionControl& s) {
  session_ = &s;
  host_.set_session(s);
  host_.step_belt();
  if (!begun_ && ready_to_begin(s)) {
    begun_ = true;
    samples_ = 0;
    calibrated_at_s_ = s.now_s();
  }
  // The paper resets the IMU calibration after 30 minutes of use: prompt the
  // operator (BWS_PROTOCOL) every recalibration_s of walking since it.
  const double every = options_.recalibration_s;
  if (begun_ && s.now_s() - calibrated_at_s_ >= every * (recalibration_prompts_ + 1)) {
    ++recalibration_prompts_;
    s.protocol_event(protocol_event_t::KIND_LOG, "",
                     "recalibration due: the IMU calibration is " + number_text(every * recalibration_prompts_ / 60.0) +
                         " min old (the paper recalibrates every 30 min); stand the subject still for 3 s at the "
                         "next rest");
  }
  if (begun_ && runner_->status() == lua::ProtocolRunner::Status::Running && samples_ % steps_every_ == 0) {
    runner_->step(s.now_s());
    check_health();
  }
  ++samples_;
  // The host's heartbeat (the supervisor's script watchdog), every sample.
  if (LiftSession* l = s.lift()) l->script_heartbeat(s.now_us(), runner_->healthy());
}

void ScriptSession::on_cycle(SessionControl& s, const kinematics::GaitCycle& c, bool paretic) {
  session_ = &s;
  host_.set_session(s);
  ++cycles_total_;
  host_.count_cycle();
  stance_pct_[index(c.side)] = c.stance_pct;
  lua::CycleEvent e;
  e.index = c.index;
  e.side = side_word(c.side);
  e.paretic = paretic;
  e.start_s = c.t_start_s;
  e.end_s = c.t_end_s;
  e.duration_s = c.duration_s;
  e.stance_pct = c.stance_pct;
  e.swing_pct = 100.0 - c.stance_pct;
  e.hip_rom_deg = deg(c.hip_rom_rad);
  e.knee_rom_deg = deg(c.knee_rom_rad);
  e.speed_mps = host_.treadmill_speed();
  const double a = stance_pct_[0], b = stance_pct_[1];
  e.stance_symmetry_pct = (a >= 0.0 && b >= 0.0) ? 100.0 * std::abs(a - b) / (0.5 * (a + b)) : std::nan("");
  runner_->deliver_cycle(e);
  check_health();
}

void ScriptSession::on_safety(SessionControl& s, const safety_state_t& t) {
  session_ = &s;
  host_.set_session(s);
  runner_->deliver_safety(supervisor::safe_state_name(static_cast<supervisor::SafeState>(t.state)), t.text);
  check_health();
}

bool ScriptSession::finished() const { return runner_ && runner_->status() != lua::ProtocolRunner::Status::Running; }

void ScriptSession::end(SessionControl& s, const std::string& outcome) {
  session_ = &s;
  host_.set_session(s);
  host_.close_phase();
  s.protocol_event(protocol_event_t::KIND_LOG, "", "protocol " + std::string(lua::to_string(runner_->status())) +
                                                        ", session " + outcome);
}

const std::string& ScriptSession::error() const {
  static const std::string none;
  return runner_ ? runner_->error() : none;
}

bool ScriptSession::script_finished() const {
  return runner_ && runner_->status() == lua::ProtocolRunner::Status::Finished;
}

nlohmann::json ScriptSession::report() const {
  nlohmann::json phases = nlohmann::json::array();
  for (const PhaseRecord& p : host_.phases())
    phases.push_back({{"name", p.name}, {"start_s", p.start_s}, {"duration_s", p.duration_s}, {"cycles", p.cycles}});
  nlohmann::json clipped = nlohmann::json::array();
  for (const RequestClip& c : host_.clips())
    clipped.push_back({{"t_s", c.t_s}, {"command", c.command}, {"requested", c.requested}, {"granted", c.granted},
                       {"limit", c.limit}});
  return {{"phases", phases}, {"clipped", clipped}, {"finished", script_finished()},
          {"error", error().empty() ? nlohmann::json(nullptr) : nlohmann::json(error())}};
}

void ScriptSession::check_health() {
  if (error_reported_ || runner_->healthy()) return;
  error_reported_ = true;
  session_->protocol_event(protocol_event_t::KIND_SCRIPT_ERROR, "", runner_->error());
  // The supervisor holds the lift (CAUSE_SCRIPT_ERROR) from the next tick.
  if (LiftSession* l = session_->lift()) l->report_script_error(session_->now_us());
}

}  // namespace bws::session
