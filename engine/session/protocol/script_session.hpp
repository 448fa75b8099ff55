#pragma once
// A protocol script driving a simulated session (`bws run --sim`, `bws check`):
// the protocol runner stepped by the session, asking through a SessionHost
// (session_host.hpp: what a script may ask -> what the session lets a driver do).
//
// Inputs : the protocol file, the subject, the session's samples, cycles and
//          safety transitions (SessionDriver callbacks).
// Outputs: requests to the lift and belt, each checked against the envelope
//          the device config gives (a clipped request is granted at the limit
//          and reported on BWS_SAFETY); BWS_PROTOCOL phases, marks and notes;
//          capture segments; a summary of phases and clips (`bws check --json`).
// When the script fails (any error, its instruction budget, its memory cap)
// the session is told at once: BWS_PROTOCOL KIND_SCRIPT_ERROR with
// "file:line: message", the supervisor goes to hold (CAUSE_SCRIPT_ERROR), and
// the session ends after its rest.
//
// The script is stepped at kStepHz of session time and reaches the session
// only between control ticks. A batch run steps it on the session thread, so
// it is deterministic tick for tick. A real-time run gives it its own thread
// (script_thread.hpp) and its calls take the session gate; the session never
// waits for it, so a script stuck in a library call that the instruction hook
// cannot interrupt stops answering, the supervisor's script watchdog holds the
// lift (CAUSE_SCRIPT_ERROR, "protocol host silent"), and after stall_limit_s
// the script is stopped as failed.

#include "lua/protocol_runner.hpp"
#include "session/protocol/script_thread.hpp"
#include "session/protocol/session_host.hpp"
#include "session/simulation/session_driver.hpp"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

namespace bws::session {

// How the session runs its script: Lockstep, on the session thread between
// ticks (batch runs: the same inputs give the same log); Free, on its own
// thread, never waited for (real-time runs: the control loop keeps its ticks
// whatever the script does).
enum class ScriptPacing { Lockstep, Free };

struct ScriptSessionOptions {
  std::string protocol_path;
  lua::SubjectInfo subject;
  bool clinic = false;
  double recalibration_s = 1800.0;  // prompt a recalibration this often (the paper: 30 min)
  lua::SandboxOptions sandbox;  // seed and print are set by the session
  ScriptPacing pacing = ScriptPacing::Lockstep;
  // Free pacing: a script inside one step or callback for this long (wall
  // time) is stopped as failed: a script error, the lift holds, the session
  // rests and ends. Only a library call can take that long (the instruction
  // budget bounds Lua code).
  double stall_limit_s = 10.0;
};

class ScriptSession final : public SessionDriver {
 public:
  static constexpr double kStepHz = 10.0;  // script resumes per second of session time

  explicit ScriptSession(ScriptSessionOptions options);
  ~ScriptSession() override;

  // SessionDriver.
  void start(SessionControl& session) override;
  void on_sample(SessionControl& session) override;
  void on_cycle(SessionControl& session, const kinematics::GaitCycle& cycle, bool paretic) override;
  void on_safety(SessionControl& session, const safety_state_t& transition) override;
  bool finished() const override;
  bool sets_the_belt() const override { return true; }  // a protocol's speed schedule is the belt's
  void end(SessionControl& session, const std::string& outcome) override;
  std::string failure() const override;
  // The protocol's bws.wait.seconds / bws.wait.cycles (read under the
  // session gate: run_job publishes it there) and its line (batch pacing
  // only: the runner is on the session thread; "" in real time).
  DriverWait waiting() const override;
  std::string wait_site() const override;

  // Results.
  const std::string& error() const;  // "file:line: message", "" if the script did not fail
  bool script_finished() const;      // the main chunk returned
  const std::vector<PhaseRecord>& phases() const { return host_.phases(); }
  const std::vector<RequestClip>& clips() const { return host_.clips(); }
  nlohmann::json report() const;     // {phases:[...], clipped:[...], error, finished}

  // The bridge the script calls (a console on the same session shares its belt ramp).
  SessionHost& host() { return host_; }

 private:
  struct Core;
  bool ready_to_begin(SessionControl& s) const;
  bool running() const;
  void run_job(Core& core, const ScriptJob& job);  // the script thread
  void dispatch(const ScriptJob& job);             // the session thread
  void stalled(double for_s);  // stop a script stuck in one job: a script error
  void check_health();       // a failed script: report once, hold the lift

  ScriptSessionOptions options_;
  SessionHost host_;
  SessionControl* session_ = nullptr;  // valid between start() and end()
  // What the script thread uses (its runner, its gated host, the status it
  // publishes), shared with that thread so that it outlives a stuck job.
  std::shared_ptr<Core> core_;
  std::unique_ptr<ScriptThread> thread_;  // Free pacing only; after core_ and host_: it ends first
  bool dropped_reported_ = false;
  bool error_reported_ = false;
  bool begun_ = false;
  double calibrated_at_s_ = 0.0;
  int recalibration_prompts_ = 0;
  int64_t samples_ = 0;
  int steps_every_ = 10;
  // Symmetry: the latest stance % of each side.
  double stance_pct_[2] = {-1.0, -1.0};
  int cycles_total_ = 0;
};

}  // namespace bws::session
