#pragma once
// ConsoleDriver: the interactive console attached to a running session
// (`bws run --console`, `bws simulate --console`; docs/console.md). A
// SessionDriver: the session polls it once per sample (100 Hz of session
// time), never inside the control tick, and nothing it does blocks.
//
// Inputs : the console socket (ConsoleServer: one owner-only client), the
//          session's samples and cycles.
// Outputs: each command evaluated in the console's Lua environment against a
//          SessionHost (the same envelope checks and BWS_SAFETY clip reports
//          as a protocol, "console request clipped: ..."); its reply to the
//          client; BWS_CONSOLE: CONNECT, DISCONNECT, COMMAND, REPLY, ERROR,
//          LINK_LOST; the console link for the supervisor (LiftSession::console_link).
// Link-loss policy: a command that moves something (lift mode, r, beta,
// height offset, gains, belt speed) starts a console-commanded motion that
// lasts at least motion_min_s and until the request is reached (belt ramp
// done and the belt at speed, r and beta in effect equal to the request),
// at most motion_max_s. While it runs, a closed socket or no heartbeat for
// watchdogs.console_timeout_s is a lost link: the supervisor holds
// (ConsoleLost -> CAUSE_CONSOLE_LOST on BWS_SAFETY), BWS_CONSOLE says
// LINK_LOST. A "quit" from the client, or a disconnect with no console motion
// running, is a plain DISCONNECT.

#include "lua/sandbox.hpp"
#include "session/console/console_eval.hpp"
#include "session/console/console_server.hpp"
#include "session/protocol/session_host.hpp"
#include "session/simulation/session_driver.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace bws::session {
class ScriptThread;
}

namespace bws::console {

struct ConsoleOptions {
  std::string socket_path;  // "" = <session_dir>/console.sock (the session folder is made owner-only)
  lua::SubjectInfo subject;
  std::string protocol;     // bws.session.info().protocol ("" for a console-only session)
  bool clinic = false;
  lua::SandboxOptions sandbox;  // the session's: allowlist, budget, memory cap (print is the reply's)
  double motion_min_s = 2.0;    // a console-commanded motion lasts at least this long
  double motion_max_s = 60.0;   // and at most this long when its request is never reached
  // Told the socket path once it listens (the CLI prints it).
  std::function<void(const std::string& path)> on_listening;
  // Evaluate commands on a thread of their own (real-time sessions). On the
  // session thread a command runs between two ticks, and one that runs to its
  // instruction budget (tens of ms) or reads a model file (~3 ms) delays the
  // ticks after it; on its own thread it holds up only itself, and reaches
  // the session through the session gate like a real-time protocol script
  // (session/protocol/gated_host.hpp), a model swap reading its file first.
  // Batch sessions keep the session thread: they do not run in wall time,
  // and a session thread that never sleeps would keep the gate from it.
  bool own_thread = false;
};

class ConsoleDriver final : public session::SessionDriver {
 public:
  explicit ConsoleDriver(ConsoleOptions options);
  ~ConsoleDriver() override;

  // SessionDriver. The console never finishes a session: with a protocol the
  // protocol decides the end (CompositeDriver), alone the session's duration does.
  void start(session::SessionControl& session) override;
  void on_sample(session::SessionControl& session) override;
  void on_cycle(session::SessionControl& session, const kinematics::GaitCycle& cycle, bool paretic) override;
  void on_safety(session::SessionControl& session, const safety_state_t& transition) override;
  bool finished() const override { return false; }
  bool open_ended() const override { return true; }  // --duration ends a console-only session
  void end(session::SessionControl& session, const std::string& outcome) override;

  session::SessionHost& host() { return host_; }
  const std::string& socket_path() const;
  bool connected() const { return server_ && server_->connected(); }
  bool motion_active() const { return motion_active_; }
  int links_lost() const { return links_lost_; }

 private:
  struct Worker;  // the own-thread evaluator (console_driver.cpp)
  struct Evaluated {
    uint64_t client = 0;  // the connection the line came from
    std::string chunk;    // the whole chunk (empty while Incomplete)
    ConsoleEvaluator::Result result;
  };
  void handle(session::SessionControl& s, const ConsoleServer::Event& e);
  void evaluate(session::SessionControl& s, const std::string& line);
  void report(session::SessionControl& s, const Evaluated& e);
  void collect(session::SessionControl& s);
  void watch_motion(session::SessionControl& s);
  void lose_link(session::SessionControl& s, const std::string& why);
  bool request_reached(session::SessionControl& s) const;

  ConsoleOptions options_;
  session::SessionHost host_;
  std::unique_ptr<ConsoleServer> server_;
  std::unique_ptr<ConsoleEvaluator> evaluator_;  // on the session thread (own_thread false)
  std::shared_ptr<Worker> worker_;                // own_thread: shared with its thread
  std::unique_ptr<session::ScriptThread> thread_; // after worker_: it ends first
  uint64_t client_ = 0;                           // counts connections
  std::vector<ConsoleServer::Event> events_;
  std::string pending_chunk_;  // lines of an unfinished chunk ("more"), session-thread evaluation
  int64_t heartbeat_us_ = -1;
  bool motion_active_ = false;
  bool link_lost_ = false;     // reported for the current motion
  int64_t motion_since_us_ = 0;
  std::string motion_what_;
  int links_lost_ = 0;
  bool events_quit_ = false;  // the client said quit: its close is not a lost link
};

}  // namespace bws::console
