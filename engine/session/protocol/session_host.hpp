#pragma once
// SessionHost: what a script may ask (lua::ScriptHost) answered by what the
// session lets a driver do (SessionControl). One class for every Lua caller of
// a session: the protocol (ScriptSession) and the console (ConsoleDriver), so
// both get the same envelope checks and the same clip reports.
//
// Inputs : the SessionControl it is attached to (valid between the driver's
//          start() and end()), the subject, the caller's name ("protocol",
//          "console") used in BWS_SAFETY texts.
// Outputs: requests to the lift and belt, each checked against the device
//          config's envelope (a clipped request is granted at the limit, a
//          refused one not at all, and either is reported on BWS_SAFETY as
//          "<source> request clipped|refused: ..."); BWS_PROTOCOL phases,
//          marks and notes; capture segments; the phase and clip records.
// The belt ramp is a BeltRamp that two hosts may share (a protocol and a
// console on one session), so there is one belt request at a time: the last
// one asked for wins, and one ramp moves toward it.
//
// Threading: the session thread, between ticks; no call blocks.

#include "lua/script_host.hpp"
#include "session/simulation/com_estimator.hpp"
#include "session/simulation/session_driver.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace bws::session {

// What a script thread reads ahead of a model swap (GatedHost): the staged
// model, for SessionHost::swap_prepared_model. Any thread; reads no session
// state. Throws bws::Error naming the file.
struct PreparedStagedModel final : lua::PreparedModel {
  StagedModel staged;
};
std::unique_ptr<lua::PreparedModel> prepare_model_file(const std::string& path);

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

// The scripted belt request: a target, a ramp, and the commanded speed moving
// toward it once per sample (the envelope's own acceleration limit acts after).
struct BeltRamp {
  double target_mps = 0.0, ramp_mps2 = 0.0, cmd_mps = 0.0;
  bool set = false;        // a script has asked for a speed: the ramp commands the belt
  bool initialised = false;
  double last_step_s = 0.0;
  bool reached() const { return !set || cmd_mps == target_mps; }
};

// The live-tuning bounds of bws.lift.set_gains (docs/console.md): a request
// outside them is refused as a whole.
struct GainBound {
  const char* name;  // the Lua name
  double lo, hi;
  const char* unit;
};
const std::vector<GainBound>& live_gain_bounds();

struct SessionHostOptions {
  std::string source = "protocol";  // who asks: "protocol request clipped: ..." on BWS_SAFETY
  std::string protocol;             // SessionInfo::protocol
  lua::SubjectInfo subject;
  bool clinic = false;
};

class SessionHost final : public lua::ScriptHost {
 public:
  explicit SessionHost(SessionHostOptions options);

  // The driver's start(): attach to the session; the belt ramp starts from the
  // session's belt request (unless a shared ramp already did).
  void attach(SessionControl& session);
  // Every later driver callback (the same session).
  void set_session(SessionControl& session) { session_ = &session; }
  SessionControl* session_control() const { return session_; }
  // Use `other`'s belt ramp from now on (one belt request per session).
  void share_belt_with(SessionHost& other) { belt_ = other.belt_; }
  // Once per sample: the belt ramp moves toward the request (idempotent within one sample time).
  void step_belt();
  const BeltRamp& belt() const { return *belt_; }

  // Where log() (Lua print) goes; default BWS_PROTOCOL KIND_LOG.
  void set_log_sink(std::function<void(const std::string&)> sink) { log_sink_ = std::move(sink); }
  // Told of every request that moves something (mode, r, beta, offset, gains,
  // belt), after the envelope decided: the console's motion watch.
  void set_request_observer(std::function<void(const std::string& what)> observer) {
    observer_ = std::move(observer);
  }

  void close_phase();
  void count_cycle() {
    if (!phases_.empty()) ++phases_.back().cycles;
  }
  const std::vector<PhaseRecord>& phases() const { return phases_; }
  const std::vector<RequestClip>& clips() const { return clips_; }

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
  // A PreparedStagedModel (prepare_model_file) installs without reading the file.
  void swap_prepared_model(const std::string& path, std::unique_ptr<lua::PreparedModel> prepared) override;
  lua::LiftStatus lift() const override;
  lua::Granted set_lift_mode(const std::string& mode) override;
  lua::Granted set_support_ratio(double r) override;
  lua::Granted set_beta(double beta) override;
  lua::Granted set_height_offset(double m) override;
  lua::GainsInfo gains() const override;
  lua::Granted set_gains(const lua::GainsInfo& request) override;
  double treadmill_speed() const override;
  lua::Granted set_treadmill_speed(double mps, double ramp_mps2) override;
  void phase(const std::string& name) override;
  void mark(const std::string& label) override;
  void annotate(const std::string& text) override;
  void capture_start(const std::string& segment) override;
  void capture_stop() override;
  void log(const std::string& text) override;
  void report_clip(const std::string& command, const lua::Granted& g) override;

 private:
  double body_weight_n() const;
  void observed(const char* what) const {
    if (observer_) observer_(what);
  }

  SessionHostOptions options_;
  SessionControl* session_ = nullptr;
  std::shared_ptr<BeltRamp> belt_ = std::make_shared<BeltRamp>();
  std::function<void(const std::string&)> log_sink_;
  std::function<void(const std::string&)> observer_;
  std::vector<PhaseRecord> phases_;
  std::vector<RequestClip> clips_;
};

}  // namespace bws::session
