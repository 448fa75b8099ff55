#pragma once
// LiftLoop: the control-rate part of a session (DESIGN.md §2, §6). Once per
// control tick it reads the lift drive, the load cell and the treadmill,
// lets the supervisor evaluate every watchdog, turns the session's request
// (mode, r, β, height offset, belt speed) and the supervisor's state into a
// controller mode, runs the one BWS control law (motion::BwsController),
// passes the result through the one safety envelope, and writes the drives.
// Everything it reports leaves through the MessageRing.
//
// Inputs : the devices (engine/core/devices.hpp), per tick the sensing
//          side's IMU sample times and cycle ends, CoM predictions (VCHA
//          trajectory), planned moves (OMPL, made off the tick), operator
//          requests.
// Outputs: drive set-points; BWS_LIFT_CMD, BWS_LIFT_STATE, BWS_FORCE and
//          BWS_TREADMILL at publish_rate_hz; BWS_SAFETY at every transition,
//          every change of the envelope's limiting, and at 10 Hz; running
//          tracking statistics.
// Safe-state policy (docs/safety.md): degrade = constant BWS at the current
// height (force control), hold = controlled stop and hold, belt ramps down,
// stop = quick stop of both drives. A patient is never dropped: every mode
// change goes through the controller, which is bumpless.
// Control thread: tick() does not allocate, block or format strings.

#include "core/device_config.hpp"
#include "core/devices.hpp"
#include "core/types.hpp"
#include "motion/bws_controller.hpp"
#include "motion/lift_trajectory.hpp"
#include "motion/planning/lift_plan.hpp"
#include "motion/planning/plan_sampler.hpp"
#include "motion/safety_envelope.hpp"
#include "session/control/message_ring.hpp"
#include "session/supervisor/safety_message.hpp"
#include "session/supervisor/supervisor.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <optional>

namespace bws::control {
class Publisher;
}

namespace bws::session {

// What the session (protocol, console) asks of the lift. The supervisor and
// the envelope decide what it gets.
struct LiftDemand {
  motion::LiftMode mode = motion::LiftMode::ConstantForce;  // ConstantForce, Vcha or Blend
  double support_ratio = 0.2;   // r
  double beta = 0.0;            // β for Blend
  double height_offset_m = 0.0; // VCHA trajectory offset
  double treadmill_mps = 0.0;   // belt speed
};

struct LiftLoopConfig {
  DeviceConfig device;
  motion::ControllerGains gains;  // body mass goes in gains.body_mass_kg
  double publish_rate_hz = 100.0;
  double safety_report_hz = 10.0;
  // The session steps its belt request at its sample rate (a scripted ramp
  // arrives as a staircase at 100 Hz). The loop reaches each new request
  // over one such period, so a ramp reaches the drive as the ramp it is and
  // the envelope's acceleration limit acts on real steps only (a staircase
  // had it limiting, and reporting so, for 4 ticks in every 10).
  double belt_request_period_s = 0.01;
  bool patient_attached = true;
};

// Running statistics of the tick, scored while tracking (not during planned
// moves or safe states): the VCHA lift error against the commanded trajectory
// and the constant-BWS force error against r·m·g.
struct TrackingStats {
  double sum_sq_position_m2 = 0.0;
  long n_position = 0;
  double max_position_error_m = 0.0;
  double sum_sq_force_n2 = 0.0;
  long n_force = 0;
  double max_force_error_n = 0.0;
  long clipped_ticks = 0;
  double position_rmse_mm() const;
  double force_rmse_n() const;
};

// Record kinds this loop pushes on the ring; install_safety_formatters()
// registers their handlers on the publisher.
enum SafetyRecord : int { kTransitionRecord = 0, kStateRecord = 1, kClipRecord = 2 };
struct ClipRecord {
  int32_t limited = 0;   // lift_command_t LIMIT_* bits now acting (0 = no longer)
  int32_t treadmill_limited = 0;
  supervisor::SafeState state = supervisor::SafeState::Normal;
};
void install_safety_formatters(control::Publisher& publisher, const DeviceConfig& config);

class LiftLoop {
 public:
  LiftLoop(const LiftLoopConfig& config, devices::LiftDrive& lift, devices::LoadCell& load_cell,
           devices::TreadmillDrive& treadmill, control::MessageRing& ring);

  // Takes the lift where it is (measured) as the starting state, mode idle.
  void start(int64_t t_us);

  // ---- from the session, between ticks (same thread) ----
  void request(const LiftDemand& d);
  const LiftDemand& requested() const { return request_; }
  // A planned move (made off the tick); streamed until it ends, then the
  // requested mode takes over. The plan is copied.
  void follow_plan(const planning::LiftPlan& plan);
  bool following_plan() const { return plan_sampler_ != nullptr; }
  // A CoM prediction for the cycle starting at cycle_start_s. Returns false
  // when it was refused as implausible (the supervisor is told; the
  // trajectory is unchanged).
  bool on_prediction(const com_prediction_t& prediction, double cycle_start_s, int64_t t_us);
  void on_cycle_end(int64_t t_us) { inputs_.last_cycle_end_us = t_us; }
  void on_imu_sample(Segment s, int64_t t_us) { inputs_.imu_last_sample_us[index(s)] = t_us; }
  void operator_pause() { inputs_.operator_pause = true; }
  void capture_lost() { inputs_.capture_lost = true; }  // the supervisor latches it: hold
  void operator_stop() { inputs_.operator_stop = true; }
  void operator_resume() { resume_requested_ = true; }
  void set_script_health(bool error, int64_t heartbeat_us) {
    inputs_.script_error = error;
    inputs_.script_heartbeat_us = heartbeat_us;
  }
  void set_bus_off(bool off) { inputs_.bus_off = off; }
  // The console link (engine/session/console): connected, its latest
  // heartbeat, and whether a console-commanded motion runs; the supervisor
  // holds (ConsoleLost) when the link goes while a motion runs.
  void set_console_link(bool connected, int64_t heartbeat_us, bool motion_active) {
    inputs_.console_connected = connected;
    inputs_.console_heartbeat_us = heartbeat_us;
    inputs_.console_motion_active = motion_active;
  }
  // Live gain tuning, between ticks (throws bws::Error for invalid gains).
  void set_gains(const motion::ControllerGains& gains) { controller_.set_gains(gains); }
  // Watchdogs that do not apply to this session (e.g. no IMU stream in a
  // lift-only test) are fed "alive" by the loop.
  void assume_imus_alive(bool on) { imus_alive_ = on; }
  void assume_script_alive(bool on) { script_alive_ = on; }
  void assume_predictions_alive(bool on) { predictions_alive_ = on; }

  // ---- the control tick ----
  void tick(int64_t t_us);

  supervisor::SafeState safety_state() const { return supervisor_.state(); }
  const supervisor::Supervisor& supervisor() const { return supervisor_; }
  const motion::BwsController& controller() const { return controller_; }
  const motion::LiftTrajectory& trajectory() const { return trajectory_; }
  const devices::LiftFeedback& lift_feedback() const { return lift_fb_; }
  const devices::TreadmillFeedback& treadmill_feedback() const { return belt_fb_; }
  const devices::ForceReading& force() const { return force_; }
  const motion::LiftEnvelopeResult& last_command() const { return env_; }
  const TrackingStats& stats() const { return stats_; }
  double force_target_n() const { return out_.force_target_n; }
  // The controller's last output: β and r in effect (rate-limited toward the request).
  const motion::ControllerOutput& output() const { return out_; }
  uint64_t ticks() const { return ticks_; }
  uint64_t refused_predictions() const { return refused_predictions_; }

 private:
  motion::LiftMode mode_for_state() const;
  void publish(int64_t t_us, const motion::TreadmillEnvelopeResult& belt);
  void report_safety(int64_t t_us, const motion::TreadmillEnvelopeResult& belt);
  void score(const devices::LiftFeedback& fb);

  LiftLoopConfig config_;
  devices::LiftDrive& lift_;
  devices::LoadCell& load_cell_;
  devices::TreadmillDrive& treadmill_;
  control::MessageRing& ring_;
  supervisor::Supervisor supervisor_;
  motion::BwsController controller_;
  motion::SafetyEnvelope envelope_;
  motion::LiftTrajectory trajectory_;
  supervisor::StateReportSchedule safety_schedule_;
  int64_t publish_period_us_;
  int64_t next_publish_us_ = 0;

  LiftDemand request_;
  double belt_demand_mps_ = 0.0;  // moving toward request_.treadmill_mps
  double belt_slew_mps2_ = 0.0;   // at this rate
  supervisor::SupervisorInputs inputs_;
  bool resume_requested_ = false;
  bool imus_alive_ = false, script_alive_ = true, predictions_alive_ = false;
  std::unique_ptr<planning::LiftPlan> plan_;
  std::unique_ptr<planning::PlanSampler> plan_sampler_;
  devices::LiftFeedback lift_fb_{};
  devices::ForceReading force_{};
  devices::TreadmillFeedback belt_fb_{};
  motion::ControllerOutput out_{};
  motion::LiftEnvelopeResult env_{};
  int32_t last_limited_ = 0, last_belt_limited_ = 0;
  supervisor::SafeState applied_state_ = supervisor::SafeState::Normal;
  TrackingStats stats_;
  lift_command_t cmd_msg_{};
  uint64_t ticks_ = 0;
  uint64_t refused_predictions_ = 0;
  double period_s_;
};

}  // namespace bws::session
