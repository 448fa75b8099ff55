#include "session/console/console_driver.hpp"

#include "bws/console_event_t.hpp"
#include "core/error.hpp"
#include "session/console/wire.hpp"
#include "session/protocol/gated_host.hpp"
#include "session/protocol/script_thread.hpp"

#include <cmath>
#include <cstdio>
#include <sys/stat.h>

namespace bws::console {
namespace {

session::SessionHostOptions host_options(const ConsoleOptions& o) {
  session::SessionHostOptions h;
  h.source = "console";
  h.protocol = o.protocol;
  h.subject = o.subject;
  h.clinic = o.clinic;
  return h;
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s", s);
  return buf;
}

constexpr double kBeltReachedMps = 0.02;  // the belt is "at speed" within this
constexpr double kRatioReached = 1e-3;    // r and beta in effect "equal" the request within this

}  // namespace

// The own-thread evaluator (ConsoleOptions::own_thread): everything its
// thread touches. The thread may outlive the driver (a command stuck in a
// library call when the session ends), so it shares this; `done` is touched
// only under the session gate, by the thread to add and by the session
// thread to take.
struct ConsoleDriver::Worker {
  Worker(lua::ScriptHost& host, control::SessionGate& gate, const lua::SandboxOptions& sb)
      : gated(host, gate, session::prepare_model_file), evaluator(gated, sb) {}
  session::GatedHost gated;
  ConsoleEvaluator evaluator;
  std::string pending;  // lines of an unfinished chunk ("more"), of connection pending_client
  uint64_t pending_client = 0;
  std::vector<Evaluated> done;

  // On the worker thread; never throws (ScriptThread's contract).
  void run(const session::ScriptJob& job) {
    if (job.client != pending_client) {  // a new connection starts afresh
      pending.clear();
      pending_client = job.client;
    }
    Evaluated e;
    e.client = job.client;
    const std::string chunk = pending.empty() ? job.text : pending + "\n" + job.text;
    try {
      e.result = evaluator.eval(chunk);
    } catch (const std::exception& ex) {
      e.result = {ConsoleEvaluator::Result::Status::Error, std::string("console: ") + ex.what()};
    }
    if (e.result.status == ConsoleEvaluator::Result::Status::Incomplete) {
      pending = chunk;
    } else {
      pending.clear();
      e.chunk = chunk;
    }
    gated.with_gate([&] { done.push_back(std::move(e)); });  // dropped once the session has ended
  }
};

ConsoleDriver::ConsoleDriver(ConsoleOptions options) : options_(std::move(options)), host_(host_options(options_)) {
  if (!(options_.motion_min_s >= 0.0 && options_.motion_max_s >= options_.motion_min_s))
    throw Error("console: motion_min_s (" + seconds_text(options_.motion_min_s) + ") must be >= 0 and <= motion_max_s (" +
                seconds_text(options_.motion_max_s) + ")");
}

ConsoleDriver::~ConsoleDriver() {
  // A session cut short by an exception did not end() this driver: its
  // command thread must not reach the host any more.
  if (worker_) worker_->gated.close("the session has ended");
  thread_.reset();
}

const std::string& ConsoleDriver::socket_path() const {
  static const std::string none;
  return server_ ? server_->path() : none;
}

void ConsoleDriver::start(session::SessionControl& s) {
  host_.attach(s);
  std::string path = options_.socket_path;
  if (path.empty()) {
    // The default socket sits in the session folder, which this session just
    // made: owner-only, so the socket's directory keeps everyone else out.
    if (chmod(s.session_dir().c_str(), 0700) != 0)
      throw Error("console: cannot make the session folder " + s.session_dir() + " owner-only (chmod 700)");
    path = ConsoleServer::default_path(s.session_dir());
  }
  server_ = std::make_unique<ConsoleServer>(path);
  lua::SandboxOptions sb = options_.sandbox;
  sb.seed = s.seed();
  if (options_.own_thread) {
    worker_ = std::make_shared<Worker>(host_, s.gate(), sb);
    thread_ = std::make_unique<session::ScriptThread>([w = worker_](const session::ScriptJob& job) { w->run(job); });
  } else {
    evaluator_ = std::make_unique<ConsoleEvaluator>(host_, sb);
  }
  host_.set_request_observer([this](const std::string& what) {
    // A request that moves something: the console-commanded motion (re)starts now.
    motion_active_ = true;
    link_lost_ = false;
    motion_since_us_ = host_.session_control()->now_us();
    motion_what_ = what;
  });
  if (options_.on_listening) options_.on_listening(path);
}

void ConsoleDriver::on_sample(session::SessionControl& s) {
  host_.set_session(s);
  host_.step_belt();
  events_.clear();
  server_->poll(events_);
  for (const ConsoleServer::Event& e : events_) handle(s, e);
  collect(s);
  server_->flush();
  watch_motion(s);
  if (session::LiftSession* l = s.lift()) l->console_link(server_->connected(), heartbeat_us_, motion_active_);
}

void ConsoleDriver::on_cycle(session::SessionControl& s, const kinematics::GaitCycle&, bool) {
  host_.set_session(s);
  host_.count_cycle();
}

void ConsoleDriver::on_safety(session::SessionControl& s, const safety_state_t&) { host_.set_session(s); }

void ConsoleDriver::end(session::SessionControl& s, const std::string& outcome) {
  host_.set_session(s);
  if (thread_) {
    bool stopped = true;
    {
      // The command in progress may be waiting for the gate: let go while it finishes.
      control::SessionGate::Released waiting(s.gate());
      stopped = thread_->stop(session::ScriptThread::kStopWaitS);
    }
    collect(s);  // its reply is logged with the rest
    worker_->gated.close("the session has ended");
    if (!stopped)
      s.console_event(console_event_t::KIND_ERROR,
                      "a console command was still inside a library call when the session ended; it is left to "
                      "finish on its own and can no longer reach the session");
  }
  if (server_ && server_->connected()) {
    s.console_event(console_event_t::KIND_DISCONNECT, "the session ended (" + outcome + ")");
    server_->close_client("the session ended (" + outcome + ")");
  }
  server_.reset();  // the socket file goes with it
}

void ConsoleDriver::handle(session::SessionControl& s, const ConsoleServer::Event& e) {
  using Kind = ConsoleServer::Event::Kind;
  switch (e.kind) {
    case Kind::Connected:
      heartbeat_us_ = s.now_us();
      ++client_;
      pending_chunk_.clear();
      s.console_event(console_event_t::KIND_CONNECT, "client connected on " + server_->path());
      server_->send("hello", "bws-console 1 " + s.session_dir());
      break;
    case Kind::Ping:
      heartbeat_us_ = s.now_us();
      break;
    case Kind::Eval:
      heartbeat_us_ = s.now_us();
      evaluate(s, e.text);
      break;
    case Kind::Quit:
      // An orderly goodbye is not a lost link: the motion already asked for
      // goes on under the envelope, unwatched by the console.
      s.console_event(console_event_t::KIND_DISCONNECT,
                      motion_active_ ? "client quit during a console-commanded motion (" + motion_what_ + "); no hold"
                                     : "client quit");
      motion_active_ = false;
      server_->close_client("goodbye");
      events_quit_ = true;
      break;
    case Kind::Disconnected:
      if (events_quit_) {
        events_quit_ = false;  // the close that followed the quit
        break;
      }
      if (motion_active_ && !link_lost_)
        lose_link(s, "console link closed during a console-commanded motion (" + motion_what_ + "): " + e.text);
      else
        s.console_event(console_event_t::KIND_DISCONNECT, e.text);
      break;
    case Kind::Refused:
      s.console_event(console_event_t::KIND_DISCONNECT, "a second client was turned away: " + e.text);
      break;
  }
}

void ConsoleDriver::evaluate(session::SessionControl& s, const std::string& line) {
  if (thread_) {
    session::ScriptJob job;
    job.kind = session::ScriptJob::Kind::Console;
    job.posted_us = s.now_us();
    job.text = line;
    job.client = client_;
    if (!thread_->post(job))
      server_->send("error", "console: busy: " + std::to_string(session::ScriptThread::kDefaultSlots) +
                                 " commands are waiting; this one was dropped");
    return;  // the reply follows when the command has run (collect)
  }
  Evaluated e;
  e.client = client_;
  const std::string chunk = pending_chunk_.empty() ? line : pending_chunk_ + "\n" + line;
  e.result = evaluator_->eval(chunk);
  if (e.result.status == ConsoleEvaluator::Result::Status::Incomplete) {
    pending_chunk_ = chunk;
  } else {
    pending_chunk_.clear();
    e.chunk = chunk;
  }
  report(s, e);
}

void ConsoleDriver::collect(session::SessionControl& s) {
  if (!worker_ || worker_->done.empty()) return;
  std::vector<Evaluated> done;
  done.swap(worker_->done);  // the session thread holds the gate here
  for (const Evaluated& e : done) report(s, e);
}

void ConsoleDriver::report(session::SessionControl& s, const Evaluated& e) {
  // A reply for a connection that has gone is logged, not sent to the next one.
  const bool to_client = e.client == client_ && server_ && server_->connected();
  if (e.result.status == ConsoleEvaluator::Result::Status::Incomplete) {
    if (to_client) server_->send("more");
    return;
  }
  // Logged once the command has run, so both share the session time at which
  // its effects were in place; the COMMAND event comes first in the log.
  s.console_event(console_event_t::KIND_COMMAND, e.chunk);
  const bool error = e.result.status == ConsoleEvaluator::Result::Status::Error;
  s.console_event(error ? console_event_t::KIND_ERROR : console_event_t::KIND_REPLY, e.result.text);
  if (to_client) server_->send(error ? "error" : "ok", e.result.text);
}

bool ConsoleDriver::request_reached(session::SessionControl& s) const {
  session::LiftSession* l = s.lift();
  if (!l) return true;
  if (!l->walking() || l->loop().following_plan()) return false;  // requests wait for gait onset
  const session::BeltRamp& b = host_.belt();
  if (b.set && (!b.reached() || std::abs(l->loop().treadmill_feedback().speed_mps - b.target_mps) > kBeltReachedMps))
    return false;
  const motion::ControllerOutput& out = l->loop().output();
  const double beta_target = l->strategy() == session::Strategy::Vcha    ? 1.0
                             : l->strategy() == session::Strategy::Blend ? l->beta()
                                                                         : 0.0;
  return std::abs(out.support_ratio - l->support_ratio()) <= kRatioReached &&
         std::abs(out.beta - beta_target) <= kRatioReached;
}

void ConsoleDriver::watch_motion(session::SessionControl& s) {
  if (!motion_active_) return;
  session::LiftSession* l = s.lift();
  const int64_t now = s.now_us();
  if (!link_lost_ && l && server_->connected()) {
    const double silent_s = static_cast<double>(now - heartbeat_us_) * 1e-6;
    if (silent_s > l->device().watchdogs.console_timeout_s)
      lose_link(s, "no console heartbeat for " + seconds_text(silent_s) + " (watchdogs.console_timeout_s " +
                       seconds_text(l->device().watchdogs.console_timeout_s) +
                       ") during a console-commanded motion (" + motion_what_ + ")");
  }
  if (link_lost_) {
    // The supervisor holds from the tick after the loss; then nothing the
    // console asked for moves any more, and the motion is over.
    if (!l || l->safety_state() >= supervisor::SafeState::Hold) {
      motion_active_ = false;
      link_lost_ = false;
    }
    return;
  }
  const double elapsed_s = static_cast<double>(now - motion_since_us_) * 1e-6;
  if (elapsed_s >= options_.motion_min_s && (elapsed_s >= options_.motion_max_s || request_reached(s)))
    motion_active_ = false;
}

void ConsoleDriver::lose_link(session::SessionControl& s, const std::string& why) {
  link_lost_ = true;
  ++links_lost_;
  s.console_event(console_event_t::KIND_LINK_LOST, why + "; the lift holds (CAUSE_CONSOLE_LOST)");
}

}  // namespace bws::console
