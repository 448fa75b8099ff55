#pragma once
// ScriptThread: the protocol script's own thread (DESIGN.md §7), and in a
// real-time run the console's (session/console/console_driver.hpp). The
// session thread posts the script's work (load, step, a gait-cycle callback,
// a safety callback, a console command) and the script thread runs it in
// order. The instruction
// hook cannot interrupt a long C function (a pathological string pattern, a
// sort of a huge table); on its own thread such a call holds up only the
// script, and the session sees it as a script that has stopped answering.
//
// Inputs : jobs from the session thread (post); the function that runs a
//          job, given once.
// Outputs: busy_since_us(), the session time of the oldest job not yet
//          done, which the session turns into the supervisor's script
//          heartbeat (a job that runs longer than script_timeout_s is a
//          silent script: hold); running_for_s(), its wall time so far.
// Pacing : a batch run waits for every job (wait_idle), so it stays
//          deterministic tick for tick; a real-time run never waits.
//
// No allocation per post once the slots' strings have grown. A job that is
// still running when the session ends is left to finish on its own: the
// thread is detached and keeps what it uses alive (the shared state, and
// whatever the job function owns), so nothing it touches is freed under it.

#include "lua/script_host.hpp"
#include "session/control/session_gate.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

namespace bws::session {

struct ScriptJob {
  enum class Kind { Load, Step, Cycle, Safety, Console };
  Kind kind = Kind::Step;
  int64_t posted_us = 0;  // session time when posted
  double now_s = 0.0;     // Step: the step clock
  lua::CycleEvent cycle;  // Cycle
  std::string state, cause;  // Safety
  std::string text;          // Console: one line from the client
  uint64_t client = 0;       // Console: which connection it came from
};

class ScriptThread {
 public:
  static constexpr size_t kDefaultSlots = 32;

  // `run` is called on the script thread, one job at a time, and must not throw.
  explicit ScriptThread(std::function<void(const ScriptJob&)> run, size_t slots = kDefaultSlots);
  ~ScriptThread();  // stop(kStopWaitS)
  ScriptThread(const ScriptThread&) = delete;
  ScriptThread& operator=(const ScriptThread&) = delete;

  static constexpr double kStopWaitS = 1.0;

  // Session thread. False: every slot is taken (the job is dropped) or the
  // thread is stopping.
  bool post(const ScriptJob& job);
  // Session thread, holding `gate`: lets go of it and waits until every
  // posted job has run. False: still not done after `limit_s` of wall time.
  bool wait_idle(control::SessionGate& gate, double limit_s);
  // The posting time of the oldest job not yet done; -1 when idle.
  int64_t busy_since_us() const;
  // Wall seconds the job in progress has run; 0 when none runs.
  double running_for_s() const;
  // Ends the thread once the job in progress returns; jobs still waiting are
  // dropped. False: the job had not returned after `limit_s` of wall time;
  // the thread is detached and ends when it does.
  bool stop(double limit_s);
  bool abandoned() const { return abandoned_; }

 private:
  struct State;
  static void loop(const std::shared_ptr<State>& st);

  std::shared_ptr<State> state_;
  std::thread thread_;
  bool abandoned_ = false;
};

}  // namespace bws::session
