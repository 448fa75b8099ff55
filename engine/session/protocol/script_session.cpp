#include "session/protocol/script_session.hpp"
#include "core/text.hpp"

#include "bws/protocol_event_t.hpp"
#include "core/error.hpp"
#include "core/rotation.hpp"
#include "session/protocol/gated_host.hpp"
#include "session/supervisor/faults.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bws::session {
namespace {

SessionHostOptions host_options(const ScriptSessionOptions& o) {
  SessionHostOptions h;
  h.source = "protocol";
  h.protocol = o.protocol_path;
  h.subject = o.subject;
  h.clinic = o.clinic;
  return h;
}

}  // namespace

// What the script thread works with. Everything in it is touched by the
// script thread, or by the session thread under the gate; the status fields
// are the runner's, published under the gate after every job, so the session
// thread never reads the runner while the script runs.
struct ScriptSession::Core {
  Core(lua::ScriptHost& host, control::SessionGate& gate, std::string protocol, lua::SandboxOptions sb)
      : gated(host, gate, prepare_model_file), path(std::move(protocol)), sandbox(std::move(sb)) {}
  GatedHost gated;
  const std::string path;  // the protocol file (a copy: the thread may outlive the session)
  lua::SandboxOptions sandbox;
  std::unique_ptr<lua::ProtocolRunner> runner;
  lua::ProtocolRunner::Status status = lua::ProtocolRunner::Status::NotStarted;
  std::string error;
  DriverWait wait;  // the runner's, after each step
};

ScriptSession::ScriptSession(ScriptSessionOptions options) : options_(std::move(options)), host_(host_options(options_)) {}

ScriptSession::~ScriptSession() {
  // A session that ended closed the host already; one cut short by an
  // exception did not, and its script must not reach it any more.
  if (core_) core_->gated.close("the session has ended");
  thread_.reset();
}

// ---------------------------------------------------------------- driver

void ScriptSession::start(SessionControl& s) {
  session_ = &s;
  host_.attach(s);
  lua::SandboxOptions sb = options_.sandbox;
  sb.seed = s.seed();
  core_ = std::make_shared<Core>(host_, s.gate(), options_.protocol_path, sb);
  GatedHost* gated = &core_->gated;
  core_->sandbox.print = [gated](const std::string& line) { gated->log(line); };
  // A batch run steps its script on the session thread, as the session
  // would wait for every job anyway: a thread hand-off per step and per
  // cycle showed in a replay's profile as futex wake-ups and context
  // switches. A real-time run gives it its own.
  if (options_.pacing == ScriptPacing::Free)
    thread_ = std::make_unique<ScriptThread>([core = core_, this](const ScriptJob& job) { run_job(*core, job); });
  steps_every_ = std::max(1, static_cast<int>(std::lround(100.0 / kStepHz)));
  if (LiftSession* l = s.lift()) {
    l->watch_script();
    l->script_heartbeat(s.now_us(), true);
  }
  // Loaded now, in every pacing, so that a script that does not even load
  // stops the session before the subject walks; its main chunk starts after
  // the standing calibration (begin()).
  ScriptJob load;
  load.kind = ScriptJob::Kind::Load;
  load.posted_us = s.now_us();
  if (!thread_) {
    run_job(*core_, load);
  } else {
    thread_->post(load);
    if (!thread_->wait_idle(s.gate(), options_.stall_limit_s)) stalled(options_.stall_limit_s);
  }
}

// The script thread (or the session thread in a batch run). Outside
// with_gate it touches only `core`: the session (and `this`) may have ended
// while a job was stuck.
void ScriptSession::run_job(Core& core, const ScriptJob& job) {
  std::string thrown;
  try {
    switch (job.kind) {
      case ScriptJob::Kind::Load:
        core.runner = std::make_unique<lua::ProtocolRunner>(core.gated, core.sandbox);
        core.runner->start(core.path);
        break;
      case ScriptJob::Kind::Step: core.runner->step(job.now_s); break;
      case ScriptJob::Kind::Cycle: core.runner->deliver_cycle(job.cycle); break;
      case ScriptJob::Kind::Safety: core.runner->deliver_safety(job.state, job.cause); break;
      case ScriptJob::Kind::Console: break;  // the console's own thread runs these, never posted here
    }
  } catch (const std::exception& e) {
    thrown = core.path + ": " + e.what();  // the runner keeps script failures itself
  }
  // Published under the gate, unless the session has closed the host (it
  // ended, or stopped this script as stalled): then nothing here is the
  // session's business any more, and `this` may be gone.
  core.gated.with_gate([&] {
    if (!core.runner || !thrown.empty()) {
      core.status = lua::ProtocolRunner::Status::Error;
      core.error = thrown.empty() ? core.path + ": the script did not start" : thrown;
    } else {
      core.status = core.runner->status();
      core.error = core.runner->error();
      const lua::ProtocolRunner::Wait& w = core.runner->wait();
      core.wait = {w.until_s, w.cycles, w.either_side};
    }
    check_health();
  });
}

bool ScriptSession::running() const { return core_ && core_->status == lua::ProtocolRunner::Status::Running; }

void ScriptSession::dispatch(const ScriptJob& job) {
  if (!running()) return;
  if (!thread_) {
    run_job(*core_, job);
    return;
  }
  if (!thread_->post(job) && !dropped_reported_) {
    // Only a script that has stopped answering lets its slots fill; the
    // supervisor holds the lift for that already. Said once.
    dropped_reported_ = true;
    session_->protocol_event(protocol_event_t::KIND_LOG, "",
                             "the protocol script is behind: its events are being dropped");
  }
}

void ScriptSession::stalled(double for_s) {
  core_->gated.close("stalled in a library call");
  core_->status = lua::ProtocolRunner::Status::Error;
  core_->error = options_.protocol_path + ": the script has been inside one call for more than " +
                 formatted("%.4g", for_s) +
                 " s of wall time and was stopped (a library call the instruction budget does not weigh, e.g. "
                 "load of a huge chunk, or a pattern under a budget raised with --script-budget)";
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
                     "recalibration due: the IMU calibration is " + formatted("%.4g", every * recalibration_prompts_ / 60.0) +
                         " min old (the paper recalibrates every 30 min); stand the subject still for 3 s at the "
                         "next rest");
  }
  if (begun_ && running() && samples_ % steps_every_ == 0) {
    ScriptJob step;
    step.kind = ScriptJob::Kind::Step;
    step.posted_us = s.now_us();
    step.now_s = s.now_s();
    dispatch(step);
  }
  ++samples_;
  if (thread_ && running() && thread_->running_for_s() > options_.stall_limit_s) stalled(options_.stall_limit_s);
  // The script's heartbeat (the supervisor's script watchdog), every sample:
  // now while the script thread keeps up, else when it last did (the
  // posting time of the oldest job it has not finished).
  if (LiftSession* l = s.lift()) {
    const int64_t busy_since = thread_ ? thread_->busy_since_us() : -1;
    l->script_heartbeat(busy_since < 0 ? s.now_us() : busy_since,
                        core_->status != lua::ProtocolRunner::Status::Error);
  }
}

void ScriptSession::on_cycle(SessionControl& s, const kinematics::GaitCycle& c, bool paretic) {
  session_ = &s;
  host_.set_session(s);
  ++cycles_total_;
  host_.count_cycle();
  stance_pct_[index(c.side)] = c.stance_pct;
  ScriptJob job;
  job.kind = ScriptJob::Kind::Cycle;
  job.posted_us = s.now_us();
  lua::CycleEvent& e = job.cycle;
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
  dispatch(job);
}

void ScriptSession::on_safety(SessionControl& s, const safety_state_t& t) {
  session_ = &s;
  host_.set_session(s);
  ScriptJob job;
  job.kind = ScriptJob::Kind::Safety;
  job.posted_us = s.now_us();
  job.state = supervisor::safe_state_name(static_cast<supervisor::SafeState>(t.state));
  job.cause = t.text;
  dispatch(job);
}

DriverWait ScriptSession::waiting() const { return running() ? core_->wait : DriverWait{}; }

std::string ScriptSession::wait_site() const {
  return running() && !thread_ && core_->runner ? core_->runner->wait_site() : "";
}

bool ScriptSession::finished() const { return core_ && core_->status != lua::ProtocolRunner::Status::Running; }

std::string ScriptSession::failure() const {
  return core_ && core_->status == lua::ProtocolRunner::Status::Error ? "script_error" : "";
}

void ScriptSession::end(SessionControl& s, const std::string& outcome) {
  session_ = &s;
  host_.set_session(s);
  host_.close_phase();
  const lua::ProtocolRunner::Status status = core_ ? core_->status : lua::ProtocolRunner::Status::NotStarted;
  bool stopped = true;
  if (core_) core_->gated.close("the session has ended");
  if (thread_) {
    // A job in progress may be waiting for the gate: let go while it finishes.
    control::SessionGate::Released waiting(s.gate());
    stopped = thread_->stop(ScriptThread::kStopWaitS);
  }
  if (!stopped)
    s.protocol_event(protocol_event_t::KIND_LOG, "",
                     "the protocol script was still inside a library call when the session ended; it is left to "
                     "finish on its own and can no longer reach the session");
  s.protocol_event(protocol_event_t::KIND_LOG, "",
                   "protocol " + std::string(lua::to_string(status)) + ", session " + outcome);
}

const std::string& ScriptSession::error() const {
  static const std::string none;
  return core_ ? core_->error : none;
}

bool ScriptSession::script_finished() const {
  return core_ && core_->status == lua::ProtocolRunner::Status::Finished;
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
  if (error_reported_ || core_->status != lua::ProtocolRunner::Status::Error) return;
  error_reported_ = true;
  session_->protocol_event(protocol_event_t::KIND_SCRIPT_ERROR, "", core_->error);
  // The supervisor holds the lift (CAUSE_SCRIPT_ERROR) from the next tick.
  if (LiftSession* l = session_->lift()) l->report_script_error(session_->now_us());
}

}  // namespace bws::session
