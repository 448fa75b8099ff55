#pragma once
// What steers a simulated session besides its clock: a protocol script
// (engine/session/protocol) or the console (engine/session/console). The session calls the
// driver at a low rate (every walker sample, 100 Hz), at every finished gait
// cycle and at every safety transition, never inside the control tick; the
// driver acts through SessionControl, which the session implements. The calls
// come on the session thread; a driver may hand the work to a thread of its
// own (the protocol script does in real time), which then reaches
// SessionControl under its gate().
//
// With a driver the session's length is the driver's: the session runs until
// finished() (then rests and ends) or until SimulateOptions::duration_s,
// whichever comes first (a protocol that never ends is cut there).

#include "bws/com_prediction_t.hpp"
#include "bws/safety_state_t.hpp"
#include "kinematics/segmentation.hpp"
#include "session/control/session_gate.hpp"
#include "session/simulation/lift_session.hpp"

#include <array>
#include <limits>
#include <string>

namespace bws::session {

struct StagedModel;  // session/simulation/com_estimator.hpp

struct ImuHealth {
  bool healthy = false;   // a valid sample within the last 100 ms
  double age_s = 1e9;     // since the last valid sample
  double rate_hz = 0.0;   // valid samples over the last second
  std::array<double, 4> q_xyzw{{0, 0, 0, 1}};
};

class SessionControl {
 public:
  virtual ~SessionControl() = default;
  virtual double now_s() const = 0;
  virtual int64_t now_us() const = 0;
  virtual const std::string& session_dir() const = 0;
  virtual uint64_t seed() const = 0;
  virtual LiftSession* lift() = 0;  // null in a sensing-only session
  virtual ImuHealth imu(Segment s) const = 0;
  virtual const kinematics::AngleSample* angles() const = 0;  // null before calibration
  virtual int cycles(Side s) const = 0;                         // completed, per side
  virtual const com_prediction_t* last_prediction() const = 0;  // null before the first
  virtual std::string model_id() const = 0;                     // "" without a model
  virtual void swap_model(const std::string& path) = 0;         // at the next cycle; throws bws::Error
  virtual void swap_model(StagedModel&& staged) = 0;            // the same, the file read elsewhere (cheap)
  // BWS_PROTOCOL (kind = protocol_event_t::KIND_*); a PHASE_START opens a new phase.
  virtual void protocol_event(int8_t kind, const std::string& phase, const std::string& text) = 0;
  // BWS_SAFETY: a session request the envelope clipped or refused.
  virtual void report_clip(const std::string& text) = 0;
  // Capture directives, recorded in the manifest's "segments" and on BWS_PROTOCOL.
  virtual void capture_start(const std::string& segment) = 0;
  virtual void capture_stop() = 0;
  // BWS_CONSOLE (kind = console_event_t::KIND_*): the console's connections,
  // commands, replies and link losses (engine/session/console).
  virtual void console_event(int8_t kind, const std::string& text) = 0;
  // The session thread holds it whenever it works and lets go only while it
  // waits for its next tick: a driver's own thread (the protocol script in
  // real time) calls this interface only while holding it.
  virtual control::SessionGate& gate() = 0;
};

// The BWS_PROTOCOL mark the session makes when its driver has finished and
// the rest begins (the belt stops, the lift goes to rest). A replay steered
// by its recording ends its requests there and rests as the recording did.
inline constexpr char kSessionRestMark[] = "session rest: the belt stops and the lift goes to rest";

// A protocol inside bws.wait.seconds (the session time it ends at) or
// bws.wait.cycles (the gait cycles it still needs).
struct DriverWait {
  double until_s = -std::numeric_limits<double>::infinity();  // -inf: not a time wait
  double cycles = 0.0;       // 0: not a cycle wait
  bool either_side = false;  // the cycles count on both legs
};

class SessionDriver {
 public:
  virtual ~SessionDriver() = default;
  virtual void start(SessionControl& session) = 0;
  virtual void on_sample(SessionControl& session) = 0;
  virtual void on_cycle(SessionControl& session, const kinematics::GaitCycle& cycle, bool paretic) = 0;
  virtual void on_safety(SessionControl& session, const safety_state_t& transition) = 0;
  virtual bool finished() const = 0;
  // The session is ending (finished, cut at the maximum duration, or interrupted).
  virtual void end(SessionControl& session, const std::string& outcome) = 0;
  // Non-empty: the driver failed (e.g. "script_error"); the session's outcome.
  virtual std::string failure() const { return ""; }
  // True: the session is complete when its sample source runs out (a replay
  // steered by its recording); false: running out cuts the driver short.
  virtual bool ends_with_source() const { return false; }
  // True: the driver never ends the session itself (the console alone), so
  // the session's duration is its planned length: reaching it completes it.
  virtual bool open_ended() const { return false; }
  // The session time of the last tick, when the driver knows it (a replay
  // steered by its recording: the recorded end); -1 otherwise. The session
  // ends after that tick, so a replayed rest is as long as the recorded one.
  virtual int64_t last_tick_us() const { return -1; }
  // True: the driver owns the belt (a protocol sets every speed): the belt
  // stays at rest until the driver sets it. False: when walking starts the
  // belt runs at the walker's own speed, as in a session without a driver.
  virtual bool sets_the_belt() const { return false; }
  // What the driver's own flow waits for, when it says (its callbacks may
  // still run meanwhile). `bws check` ends a session whose driver waits past
  // its maximum duration (SimulateOptions::cut_when_idle_past_end).
  virtual DriverWait waiting() const { return {}; }
  // "file:line" of that wait, "" when unknown: asked once, when cut.
  virtual std::string wait_site() const { return ""; }
};

}  // namespace bws::session
