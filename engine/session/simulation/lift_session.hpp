#pragma once
// The lift part of a simulated session: the workflow around the control loop
// (DESIGN.md §6, issue "motion"): the lift starts parked with the harness
// barely taut; an OMPL-planned move takes it to the start of tracking (the
// harness pretension for the chosen support); constant BWS holds the subject
// through the standing calibration; when walking starts, the chosen strategy
// runs (constant BWS at r, VCHA, or the blend β), the belt ramps up. A
// request that moves the lift's height band by more than kBandChangeM is an
// OMPL-planned phase change; after a hold, resuming returns the lift to its
// band by a planned recovery move; at the end, once the belt has stopped, a
// planned move takes the lift back to rest, where it holds. Every planned
// move goes through one function (plan_and_follow): planned between ticks on
// the session thread, seeded from the session seed and the plan counter,
// logged on BWS_LIFT_PLAN and in the summary; a refusal is reported on
// BWS_SAFETY (docs/planning.md, "Planned moves in the session"). Faults can
// be injected at given times.
//
// Inputs : the plant (PlantLink: devices, physics, truth, fault switches),
//          walker samples, IMU arrivals, cycle ends and CoM predictions from
//          the sensing side, control ticks.
// Outputs: everything through the LiftLoop's ring; BWS_LIFT_PLAN per plan;
//          a summary for the manifest (tracking and force errors vs truth,
//          safety transitions, refused predictions).

#include "bws/controller_gains_t.hpp"
#include "bws/session_request_t.hpp"
#include "core/device_config.hpp"
#include "motion/bws_controller.hpp"
#include "motion/planning/escape_path.hpp"
#include "motion/planning/lift_planner.hpp"
#include "motion/planning/pelvis_estimate.hpp"
#include "session/lift/lift_loop.hpp"
#include "session/simulation/plant_link.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace bws::session {

enum class Strategy { ConstantBws, Vcha, Blend };
const char* strategy_name(Strategy s);
Strategy parse_strategy(const std::string& name);  // "constant", "vcha", "blend"; throws bws::Error
// controller_gains_t (BWS_GAINS) <-> motion::ControllerGains: the message
// holds the gains a session can change (design and live tuning); applying
// one changes those and keeps the rest of `base`.
controller_gains_t gains_message(const motion::ControllerGains& gains, int64_t utime);
motion::ControllerGains with_recorded_gains(motion::ControllerGains base, const controller_gains_t& recorded);

// session_request_t::STRATEGY_* <-> Strategy (BWS_REQUEST; unknown values are constant BWS).
int8_t request_strategy(Strategy s);
Strategy strategy_of_request(int8_t strategy);

struct ScheduledFault {
  double t_s = 0.0;
  std::string name;  // a PlantLink fault, or one of the session's: imu_dropout, prediction_missing, script_error,
                     // operator_pause, operator_stop, operator_resume
};
// "NAME@T" -> {T, NAME}; throws bws::Error naming the text.
ScheduledFault parse_scheduled_fault(const std::string& text);

struct LiftSessionOptions {
  Strategy strategy = Strategy::ConstantBws;
  double support_ratio = 0.2;   // r (constant BWS part)
  double beta = 0.5;            // β for the blend
  double height_offset_m = 0.0; // VCHA trajectory offset
  DeviceConfig device;          // validated by the caller (load_device_config) or the built-in reference
  motion::ControllerGains gains;  // body mass is set from the subject
  double publish_rate_hz = 100.0;
  std::vector<ScheduledFault> faults;
  PlantFactory make_plant;      // required
};

// What the workflow needs of the subject.
struct LiftSubject {
  double mass_kg = 75.0;
  double height_m = 1.70;
  double standing_pelvis_m = 0.95;
  double stand_s = 3.0;        // walking starts here
  double speed_mps = 1.0;      // belt speed while walking
};

class LiftSession {
 public:
  LiftSession(const LiftSessionOptions& options, const LiftSubject& subject, uint64_t seed,
              control::MessageRing& ring);
  ~LiftSession();

  double control_rate_hz() const { return options_.device.control.rate_hz; }
  // Devices up, the first planned move made. Session thread, before the first tick.
  void start(int64_t t_us);
  void on_walker_sample(double t_s, double com_height_m);
  void on_imu_samples(int64_t t_us, const std::array<bool, kNumSegments>& valid);
  // The injected imu_dropout fault is active: the sensors are silent, for
  // the session's whole sensing side (BWS_IMU, kinematics), not only here.
  bool imus_dropped() const { return imus_dropped_; }
  void on_cycle_end(int64_t t_us);
  void on_prediction(const com_prediction_t& prediction, double cycle_start_s, int64_t t_us);
  // One control tick at t_us, then the world advances one period.
  void tick(int64_t t_us);
  // From the protocol or console (session thread, between ticks). The values
  // are the session's requests; the supervisor and the envelope decide what
  // the lift does. Before gait onset they are kept and applied at onset.
  void set_strategy(Strategy s);
  void set_support_ratio(double r);      // [0, 1]
  void set_beta(double beta);            // [0, 1]
  void set_height_offset(double m);
  void set_belt_speed(double mps);       // >= 0
  void report_script_error(int64_t t_us) { loop_->set_script_health(true, t_us); }
  // A protocol host drives the session: its heartbeat is watched from now on
  // (DeviceConfig::watchdogs.script_timeout_s); beat at least that often.
  void watch_script() { loop_->assume_script_alive(false); }
  void script_heartbeat(int64_t t_us, bool healthy) { loop_->set_script_health(!healthy, t_us); }
  // The console (engine/session/console): its link and console-commanded motion
  // (the supervisor's ConsoleLost watchdog), and live gain tuning.
  void console_link(bool connected, int64_t heartbeat_us, bool motion_active) {
    loop_->set_console_link(connected, heartbeat_us, motion_active);
  }
  // Applies and records (BWS_GAINS) new controller gains; bws::Error if the
  // controller refuses them (nothing changes then).
  void set_gains(const motion::ControllerGains& gains);
  Strategy strategy() const { return options_.strategy; }
  double support_ratio() const { return options_.support_ratio; }
  double beta() const { return options_.beta; }
  double height_offset() const { return options_.height_offset_m; }
  double requested_belt_speed() const { return subject_.speed_mps; }
  const DeviceConfig& device() const { return options_.device; }
  bool walking() const { return walking_; }
  // Operator requests (SIGINT/SIGTERM come here as pause).
  void pause() { loop_->operator_pause(); }
  void capture_lost() { loop_->capture_lost(); }
  void stop() { loop_->operator_stop(); }
  // Leave hold / degrade for normal (the supervisor refuses while a cause is
  // active); leaving hold then returns the lift to its band by a planned move.
  void resume() { loop_->operator_resume(); }
  // The session is ending: the belt stops; once it has, a planned move takes
  // the lift to rest (the parked height over the standing pelvis) and it holds
  // there; if that plan is refused it holds where it is. Idempotent.
  void end(int64_t t_us);

  // A change of the lift's band height larger than this is a planned move
  // (MoveKind::PhaseChange); smaller ones are the controller's bumpless
  // transitions (docs/planning.md says why 10 mm).
  static constexpr double kBandChangeM = 0.010;
  // One planned move of the session, for the manifest.
  struct PlanRecord {
    int32_t id = 0;
    planning::MoveKind kind = planning::MoveKind::PhaseChange;
    double made_s = 0.0;             // session time the plan was made (between ticks)
    double start_s = 0.0, duration_s = 0.0;
    double from_m = 0.0, to_m = 0.0; // start and goal height
    unsigned iterations = 0, attempts = 0;
    double plan_ms = 0.0;            // wall-clock planning time (the record only; never steers anything)
    std::string pelvis_source;       // planning::pelvis_source_name
    double pelvis_uncertainty_mm = 0.0;
    double force_floor_n = 0.0;      // the harness force the zone keeps (half the support)
    std::string error;               // non-empty: refused (what BWS_SAFETY said)
  };
  const std::vector<PlanRecord>& plan_log() const { return plan_log_; }

  supervisor::SafeState safety_state() const { return loop_->safety_state(); }
  const LiftLoop& loop() const { return *loop_; }
  const PlantLink& plant() const { return *plant_; }
  nlohmann::json summary() const;

 private:
  void apply_due_faults(double t_s);
  void apply_request();  // options_ and subject_.speed_mps -> the loop (once walking)
  void plan_pretension(int64_t t_us);
  void publish_request();  // BWS_REQUEST when the request changed
  void publish_gains();    // BWS_GAINS: the controller's gains now
  // The lift's band for the current request: its height at the mean pelvis
  // and the harness force it carries there.
  struct Band {
    double z_m = 0.0;
    double force_n = 0.0;
  };
  Band band(double pelvis_mean_m) const;
  // A planned move and what the manifest records about its zone.
  struct MoveSpec {
    planning::MoveRequest request;
    std::string pelvis_source;
    double uncertainty_m = 0.0, force_floor_n = 0.0;
  };
  // The one "plan and follow" for every kind: plans, follows, logs
  // (BWS_LIFT_PLAN, plan_log_). On a bws::Error it records the refusal and
  // returns its text (empty = followed); the caller decides what the lift
  // does and reports it (report_refusal).
  std::string plan_and_follow(const MoveSpec& move);
  void report_refusal(const std::string& text);  // BWS_SAFETY, state unchanged
  // A move from the last commanded state to goal_z, with the harness zone over
  // the forecast raised to keep force_floor_n plus the forecast's uncertainty.
  MoveSpec zone_move(planning::MoveKind kind, double goal_z_m, const planning::PelvisForecast& f,
                     double force_floor_n) const;
  planning::PelvisForecast forecast() const;
  planning::LiftLimits lift_limits() const;  // the device's speed, acceleration and jerk limits
  // How a request change reaches the lift. BandMove (r, height offset): a
  // move of the lift's height band beyond kBandChangeM is planned, and a
  // refused plan refuses the request (restored, reported). ControlLaw
  // (strategy, β, belt speed): never planned, the control law blends it.
  enum class ChangeKind { BandMove, ControlLaw };
  // Applies a request change; false if it was refused. `what` names the
  // change for a refusal only: a belt ramp calls this every tick, and
  // formatting a description each time was 3 % of a replay.
  bool change_request(const std::function<void()>& mutate, const std::function<std::string()>& what, ChangeKind kind);
  void service_moves();  // between ticks (walker-sample rate): pending recovery, the rest move
  double now_s() const { return static_cast<double>(now_us_) * 1e-6; }

  LiftSessionOptions options_;
  LiftSubject subject_;
  uint64_t seed_;
  control::MessageRing& ring_;
  std::unique_ptr<PlantLink> plant_;
  std::unique_ptr<LiftLoop> loop_;
  std::unique_ptr<planning::LiftPlanner> planner_;
  double period_s_;
  size_t next_fault_ = 0;
  bool imus_dropped_ = false, predictions_dropped_ = false;
  bool walking_ = false, ending_ = false;
  int64_t now_us_ = 0;  // the last tick: the time of requests made between ticks
  int64_t stamp_us_ = 0;  // the latest session time known (tick or sample): stamps messages made between ticks
  session_request_t last_request_{};
  bool request_published_ = false;
  controller_gains_t last_gains_{};
  bool gains_published_ = false;
  int32_t plans_ = 0;       // plans followed
  int32_t plan_ids_ = 0;    // plans attempted: the plan id and the seed counter
  double plan_ms_ = 0.0;  // planning time of the pretension move (wall, for the record)
  std::vector<PlanRecord> plan_log_;
  planning::PelvisEstimate pelvis_;
  supervisor::SafeState last_state_ = supervisor::SafeState::Normal;
  bool recovery_pending_ = false;
  enum class Rest { None, WaitBelt, Moving, Holding } rest_ = Rest::None;
  // Scoring against the plant's truth.
  double sum_sq_force_truth_ = 0.0;
  long n_force_truth_ = 0;
  double min_force_n_ = 1e300;
  // How far the lift fell after the first fault. Force control moves the lift
  // with the pelvis (±2 cm per step), so the reference is the lowest the lift
  // went in the last kGaitFloorS before the fault (the gait trough), and the
  // drop below the position at the fault itself is reported alongside.
  static constexpr int kFloorBuckets = 20;  // 20 x 100 ms
  std::array<double, kFloorBuckets> floor_bucket_m_{};
  int64_t floor_bucket_index_ = -1;
  double lowest_lift_drop_m_ = 0.0;        // below the pre-fault gait floor
  double lowest_below_fault_m_ = 0.0;      // below the position at the fault
  double fault_lift_m_ = 0.0, fault_floor_m_ = 0.0;
  bool faulted_ = false;
  double min_force_after_fault_n_ = 1e300;
  std::vector<std::string> applied_faults_;
};

}  // namespace bws::session
