#pragma once
// A protocol script driving a simulated session (`bws run --sim`, `bws check`):
// the bridge between the Lua bindings' ScriptHost (what a script may ask) and
// the session's SessionControl (what the session lets a driver do).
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
// The script runs between control ticks on the session thread, stepped at
// kStepHz of session time, so a batch run is deterministic tick for tick.

#include "lua/protocol_runner.hpp"
#include "lua/script_host.hpp"
#include "session/simulation/session_driver.hpp"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

namespace bws::session {

struct ScriptSessionOptions {
  std::string protocol_path;
  lua::SubjectInfo subject;
  bool clinic = false;
  double recalibration_s = 1800.0;  // prompt a recalibration this often (the paper: 30 min)
  lua::SandboxOptions sandbox;  // seed and print are set by the session
};

struct PhaseRecord {
  std::string name;
  double start_s = 0.0, duration_s = 0.0;
  int cycles = 0;  // gait cycles (both legs) finished within it
};

struct RequestClip {
  double t_s = 0.0;
  std::string command;
  double requested = 0.0, granted = 0.0;
  std::string limit;
};

class ScriptSession final : public SessionDriver, private lua::ScriptHost {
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
  void end(SessionControl& session, const std::string& outcome) override;
  std::string failure() const override { return runner_ && !runner_->healthy() ? "script_error" : ""; }

  // Results.
  const std::string& error() const;  // "file:line: message", "" if the script did not fail
  bool script_finished() const;      // the main chunk returned
  const std::vector<PhaseRecord>& phases() const { return phases_; }
  const std::vector<RequestClip>& clips() const { return clips_; }
  nlohmann::json report() const;     // {phases:[...], clipped:[...], error, finished}

 private:
  // lua::ScriptHost.
  double now_s() const override;
  lua::SessionInfo session() const override;
  lua::SubjectInfo subject() const override { return options_.subject; }
  std::vector<lua::ImuStatus> imus() const override;
  lua::JointAngles joint_angles() const override;
  int cycles_completed(const std::string& side) const override;
  std::string model_name() const override;
  lua::PredictionInfo prediction() const override;
  void swap_model(const std::string& path) override;
  lua::LiftStatus lift() const override;
  lua::Granted set_lift_mode(const std::string& mode) override;
  lua::Granted set_support_ratio(double r) override;
  lua::Granted set_beta(double beta) override;
  lua::Granted set_height_offset(double m) override;
  double treadmill_speed() const override;
  lua::Granted set_treadmill_speed(double mps, double ramp_mps2) override;
  void phase(const std::string& name) override;
  void mark(const std::string& label) override;
  void annotate(const std::string& text) override;
  void capture_start(const std::string& segment) override;
  void capture_stop() override;
  void log(const std::string& text) override;
  void report_clip(const std::string& command, const lua::Granted& g) override;

  bool ready_to_begin(SessionControl& s) const;
  void check_health();       // a failed script: report once, hold the lift
  void close_phase();
  void ramp_belt();          // the script's belt ramp, once per sample
  double body_weight_n() const;

  ScriptSessionOptions options_;
  SessionControl* session_ = nullptr;  // valid between start() and end()
  std::unique_ptr<lua::ProtocolRunner> runner_;
  bool error_reported_ = false;
  bool begun_ = false;
  double calibrated_at_s_ = 0.0;
  int recalibration_prompts_ = 0;
  int64_t samples_ = 0;
  int steps_every_ = 10;
  // The script's belt request: target and ramp; the commanded speed moves toward it.
  double belt_target_mps_ = 0.0, belt_ramp_mps2_ = 0.0, belt_cmd_mps_ = 0.0;
  bool belt_set_ = false;
  double last_sample_s_ = 0.0;
  // Symmetry: the latest stance % of each side.
  double stance_pct_[2] = {-1.0, -1.0};
  int cycles_total_ = 0;
  std::vector<PhaseRecord> phases_;
  std::vector<RequestClip> clips_;
};

}  // namespace bws::session
