#include "session/console/console_driver.hpp"

#include "bws/console_event_t.hpp"
#include "core/error.hpp"
#include "session/console/wire.hpp"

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

ConsoleDriver::ConsoleDriver(ConsoleOptions options) : options_(std::move(options)), host_(host_options(options_)) {
  if (!(options_.motion_min_s >= 0.0 && options_.motion_max_s >= options_.motion_min_s))
    throw Error("console: motion_min_s (" + seconds_text(options_.motion_min_s) + ") must be >= 0 and <= motion_max_s (" +
                seconds_text(options_.motion_max_s) + ")");
}

ConsoleDriver::~ConsoleDriver() = default;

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
  evaluator_ = std::make_unique<ConsoleEvaluator>(host_, sb);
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
  const std::string chunk = pending_chunk_.empty() ? line : pending_chunk_ + "\n" + line;
  const ConsoleEvaluator::Result r = evaluator_->eval(chunk);
  if (r.status == ConsoleEvaluator::Result::Status::Incomplete) {
    pending_chunk_ = chunk;
    server_->send("more");
    return;
  }
  pending_chunk_.clear();
  // Logged after the evaluation so both share the session time of the
  // command; the COMMAND event comes first in the log.
  s.console_event(console_event_t::KIND_COMMAND, chunk);
  if (r.status == ConsoleEvaluator::Result::Status::Error) {
    s.console_event(console_event_t::KIND_ERROR, r.text);
    server_->send("error", r.text);
  } else {
    s.console_event(console_event_t::KIND_REPLY, r.text);
    server_->send("ok", r.text);
  }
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
