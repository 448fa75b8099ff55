#pragma once
// The BWS lift controller: ONE control law covering constant BWS, VCHA and
// their blend, plus the planned, hold and quick-stop modes (docs/motion.md).
//
// Inputs per tick:  time, the harness force (load cell), the VCHA trajectory
//   sample, a planned-move sample (planned mode), and the envelope's output of
//   the previous tick (commit()).
// Output per tick:  a desired lift state (z, ż, z̈) for the safety envelope,
//   the force target, the β and r in effect; fill() writes lift_command_t.
//
// The law (both parts run all the time):
//   z_ref = β·z_V + (1-β)·z_a
//   M·v̇_a + D·v_a = (1-w(β))·(r·m·g - F_f)              admittance, force error
//   ż_a   = (1-w(β))·(v_a + γ·f·ż_V) + w(β)·(ż_cmd + K_t·(z_cmd - z_a)) + K_bc·(z_cmd - z_ref)
// z_V: trajectory sample; F_f: load cell through a critically damped second-
// order low-pass (two poles at force_filter_hz); z_cmd: what the
// envelope commanded; w(β): quintic smoothstep from 0 at β ≤ β_track to 1 at
// β = 1, so at β = 1 the force error is not integrated and z_a follows the lift
// (anti-windup); K_bc: back-calculation of envelope clipping. β and r move
// toward their targets at bounded rates, so every change is bumpless.
// γ·f·ż_V: the prediction feed-forward. The admittance alone lets the force
// err by about D·ż_pelvis (it moves only once the force is off); moving z_a
// with the predicted CoM velocity leaves it only the prediction's error to
// correct. γ = prediction_feedforward; f fades it out once the trajectory is
// past its newest predicted cycle (docs/motion.md, "Prediction feed-forward").
//
// Control thread: update()/commit()/fill() do not allocate or throw.

#include "bws/lift_command_t.hpp"
#include "core/device_config.hpp"
#include "motion/braking.hpp"
#include "motion/lift_trajectory.hpp"
#include "motion/safety_envelope.hpp"

#include <cstdint>

namespace bws::motion {

// Values match lift_command_t::MODE_*.
enum class LiftMode : int8_t { Idle = 0, ConstantForce = 1, Vcha = 2, Blend = 3, Planned = 4, Hold = 5, QuickStop = 6 };
const char* lift_mode_name(LiftMode mode);

// The admittance (M, D) is designed from the harness stiffness k: the loop
// M s^2 + D s + k gets a natural frequency w_n and damping ratio zeta, so
// M = k / w_n^2 and D = 2 zeta k / w_n. Defaults: w_n = 55 rad/s, zeta = 0.8,
// chosen on the reference plant (hardware/sim, 4 ms drive delay, 15 Hz servo)
// with the identified k: 35 rad/s left 3.6-4.9 % of body weight of force
// ripple at 0.8-1.2 m/s, 55 rad/s 1.6-2.9 %, 62.5 rad/s 1.5-2.6 %, and at
// 67 rad/s the loop starts to ring (jerk-limited on most ticks, 3.4-4.2 %):
// 55 keeps a margin to that edge (tests/bench/control/eval_tracking). The
// field defaults below are that design for a nominal k = 10 kN/m; `bws
// identify` writes the design for the identified k. The identification engineer calls admittance_for() with the
// identified k (or sets M, D from an identified model).
struct ControllerGains {
  double harness_stiffness_npm = 10000.0;  // k: also sets the pretension stretch [N/m]
  double admittance_mass_kg = 10000.0 / (55.0 * 55.0);    // M [kg]
  double admittance_damping_nspm = 2.0 * 0.8 * 10000.0 / 55.0;  // D [N s/m]
  double force_filter_hz = 25.0;           // load-cell filter: two poles at this frequency [Hz]
  double tracking_gain = 20.0;             // K_t: admittance follows the lift near β = 1 [1/s]
  double back_calculation_gain = 50.0;     // K_bc: envelope clipping fed back [1/s]
  double tracking_blend_start = 0.9;       // β_track [1]
  double beta_rate_per_s = 0.5;            // max |dβ/dt| [1/s]
  double ratio_rate_per_s = 0.2;           // max |dr/dt| [1/s]
  // Hold braking (quick stop uses the envelope limits). The jerk must be able
  // to remove, quickly, the acceleration constant BWS may have when a fault
  // strikes (up to the device's 8 m/s^2): at 10 m/s^3 a hold from -2.6 m/s^2
  // took 0.26 s just to stop accelerating and the lift sank 66 mm.
  // Slack guard of the VCHA part (see run_law): the filtered harness force
  // VCHA may not go below; the path is raised by a force admittance until
  // the force is back. 0 disables. VCHA follows the prediction by position,
  // and a stiff harness (10 kN/m) turns a few mm of prediction error into
  // slack: without the guard the true force reached 0 N (532 of 1500 samples
  // under 20 N in 15 s of a hemiplegic III walk at r = 0.4). The guard has to
  // sit well above the force loop's own error to act in time: at 40 N the
  // true minimum was still 0 N, at 100 N it is 39-41 N (healthy and
  // hemiplegic, 20 s; docs/motion.md), i.e. the harness stays at about its
  // pretension.
  double slack_guard_n = 100.0;
  // γ: how much of the predicted CoM velocity the admittance part moves with
  // (0 = the classic constant BWS, force feedback alone; 1 = all). On the
  // reference plant γ = 1 halves the constant-BWS force error (2.2-3.0 % ->
  // 1.1-1.5 % of body weight, docs/lift-session.md); lead or an acceleration
  // feed-forward made it worse (it passes the prediction's high-frequency
  // error straight to the lift). Live-tunable (bws.lift.set_gains), on
  // BWS_GAINS.
  double prediction_feedforward = 1.0;
  double hold_accel_mps2 = 2.0;
  double hold_jerk_mps3 = 100.0;
  double body_mass_kg = 75.0;              // m of the subject [kg]
  double gravity_mps2 = 9.81;
};
// Throws bws::Error naming the field.
void validate(const ControllerGains& gains);

// The prediction feed-forward's fade: full until the trajectory is this far
// past its newest predicted cycle, zero after another kFeedforwardFade_s.
inline constexpr double kFeedforwardFullPast_s = 0.25;
inline constexpr double kFeedforwardFade_s = 0.5;
// How fast it follows ControllerInput::feedforward_allowed (0 -> 1 or back).
inline constexpr double kFeedforwardTrustRamp_s = 0.25;

inline constexpr double kDefaultAdmittanceBandwidth = 55.0;  // w_n [rad/s]
inline constexpr double kDefaultAdmittanceDamping = 0.8;     // zeta [1]
// `base` with k, M and D set for the given harness stiffness.
ControllerGains admittance_for(double harness_stiffness_npm, double bandwidth_rad_s = kDefaultAdmittanceBandwidth,
                               double damping_ratio = kDefaultAdmittanceDamping, const ControllerGains& base = {});

struct ControllerInput {
  double t_s = 0.0;
  double force_n = 0.0;
  bool force_valid = false;
  TrajectorySample vcha;     // trajectory sample at t_s
  LiftRequest planned;       // planned-move sample at t_s (planned mode)
  bool planned_valid = false;
  // The session trusts the estimator (normal state): the prediction
  // feed-forward may act. Off (degrade and worse: the safe states rely on
  // the load cell alone), it fades out over kFeedforwardTrustRamp_s.
  bool feedforward_allowed = true;
};

struct ControllerOutput {
  LiftRequest desired;          // to the envelope
  LiftMode mode = LiftMode::Idle;
  double beta = 0.0;            // β in effect
  double support_ratio = 0.0;   // r in effect
  double force_target_n = 0.0;  // r m g
  double force_filtered_n = 0.0;
  bool vcha_missing = false;    // β > 0 but no trajectory: the VCHA part held the lift position
  bool slack_guard = false;     // the slack guard raised the VCHA path this tick (force below slack_guard_n)
};

class BwsController {
 public:
  // lift: the envelope's limits (quick stop brakes with them); period_s: control period.
  BwsController(const ControllerGains& gains, const LiftLimits& lift, double period_s);

  // Starts at rest at the lift's position in Idle; β = 0, the admittance at the lift.
  void reset(const MotionState& lift, double support_ratio = 0.0);

  // Commands from the session (protocol, console, supervisor). β and r are
  // clamped to [0, 1]; a non-finite value or an unknown mode is ignored and
  // false is returned.
  bool set_mode(LiftMode mode);
  bool set_beta(double beta);             // blend target for LiftMode::Blend
  bool set_support_ratio(double ratio);

  ControllerOutput update(const ControllerInput& in);
  // What the envelope made of this tick's request.
  void commit(const LiftEnvelopeResult& envelope);
  void fill(lift_command_t& msg, int64_t utime, const ControllerOutput& out, const LiftEnvelopeResult& env) const;

  LiftMode mode() const { return mode_; }
  double admittance_position() const { return z_a_; }
  const ControllerGains& gains() const { return gains_; }
  // Live tuning (the console, between ticks): validated like the constructor's
  // (throws bws::Error naming the field); the state carries over, so the
  // change is bumpless in position. The caller bounds what may change.
  void set_gains(const ControllerGains& gains);

 private:
  static bool law_mode(LiftMode m) {
    return m == LiftMode::ConstantForce || m == LiftMode::Vcha || m == LiftMode::Blend;
  }
  double beta_target() const;
  double prediction_feedforward(const TrajectorySample& vcha) const;
  LiftRequest run_law(const ControllerInput& in, double beta_rate, double force_error, ControllerOutput& out);

  ControllerGains gains_;
  LiftLimits lift_;
  double dt_;
  double filter_alpha_;
  LiftMode mode_ = LiftMode::Idle;
  LiftMode last_mode_ = LiftMode::Idle;
  double beta_user_ = 0.0, beta_ = 0.0;
  double ratio_target_ = 0.0, ratio_ = 0.0;
  double force_stage_ = 0.0, force_f_ = 0.0;  // the two filter stages
  bool force_init_ = false;
  double z_a_ = 0.0, v_a_ = 0.0;
  double z_g_ = 0.0, v_g_ = 0.0;  // slack guard: its raised VCHA path [m], [m/s]
  double z_ref_ = 0.0;
  double feedforward_trust_ = 0.0;  // follows ControllerInput::feedforward_allowed at a bounded rate
  MotionState cmd_;       // last commanded (envelope output)
  RestProfile brake_;     // hold / quick stop / idle
  double brake_t0_ = 0.0;
  bool braking_ = false;
};

}  // namespace bws::motion
