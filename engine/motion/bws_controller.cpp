#include "motion/bws_controller.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace bws::motion {

namespace {

void require_gain(double v, const char* field) { require_positive_finite(v, "controller gains", field); }

double slew(double value, double target, double max_step) {
  return value + std::clamp(target - value, -max_step, max_step);
}

// Quintic smoothstep on [0, 1] (C2), used for the admittance's fade into tracking.
double smooth01(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
}

constexpr double kPi = 3.14159265358979323846;

}  // namespace

const char* lift_mode_name(LiftMode mode) {
  switch (mode) {
    case LiftMode::Idle: return "idle";
    case LiftMode::ConstantForce: return "constant_force";
    case LiftMode::Vcha: return "vcha";
    case LiftMode::Blend: return "blend";
    case LiftMode::Planned: return "planned";
    case LiftMode::Hold: return "hold";
    case LiftMode::QuickStop: return "quick_stop";
  }
  return "unknown";
}

void validate(const ControllerGains& g) {
  require_gain(g.harness_stiffness_npm, "harness_stiffness_npm");
  require_gain(g.admittance_mass_kg, "admittance_mass_kg");
  require_gain(g.admittance_damping_nspm, "admittance_damping_nspm");
  require_gain(g.force_filter_hz, "force_filter_hz");
  require_gain(g.tracking_gain, "tracking_gain");
  require_gain(g.back_calculation_gain, "back_calculation_gain");
  require_gain(g.beta_rate_per_s, "beta_rate_per_s");
  require_gain(g.ratio_rate_per_s, "ratio_rate_per_s");
  require_gain(g.hold_accel_mps2, "hold_accel_mps2");
  require_gain(g.hold_jerk_mps3, "hold_jerk_mps3");
  if (!(std::isfinite(g.slack_guard_n) && g.slack_guard_n >= 0.0))
    throw Error("controller gains: slack_guard_n must be >= 0, got " + std::to_string(g.slack_guard_n));
  require_gain(g.body_mass_kg, "body_mass_kg");
  require_gain(g.gravity_mps2, "gravity_mps2");
  if (!(std::isfinite(g.prediction_feedforward) && g.prediction_feedforward >= 0.0 && g.prediction_feedforward <= 1.0))
    throw Error("controller gains: prediction_feedforward (" + std::to_string(g.prediction_feedforward) +
                ") must be in [0, 1]");
  if (!(g.tracking_blend_start >= 0.0 && g.tracking_blend_start < 1.0))
    throw Error("controller gains: tracking_blend_start (" + std::to_string(g.tracking_blend_start) +
                ") must be in [0, 1)");
}

ControllerGains admittance_for(double k, double bandwidth_rad_s, double damping_ratio, const ControllerGains& base) {
  require_gain(k, "harness_stiffness_npm");
  require_gain(bandwidth_rad_s, "admittance bandwidth_rad_s");
  require_gain(damping_ratio, "admittance damping_ratio");
  ControllerGains g = base;
  g.harness_stiffness_npm = k;
  g.admittance_mass_kg = k / (bandwidth_rad_s * bandwidth_rad_s);
  g.admittance_damping_nspm = 2.0 * damping_ratio * k / bandwidth_rad_s;
  return g;
}

BwsController::BwsController(const ControllerGains& gains, const LiftLimits& lift, double period_s)
    : gains_(gains), lift_(lift), dt_(period_s) {
  validate(gains_);
  if (!(std::isfinite(period_s) && period_s > 0.0))
    throw Error("controller: period_s (" + std::to_string(period_s) + ") must be positive");
  filter_alpha_ = 1.0 - std::exp(-2.0 * kPi * gains_.force_filter_hz * dt_);
  reset(MotionState{lift.park_position_m, 0.0, 0.0});
}

void BwsController::set_gains(const ControllerGains& gains) {
  validate(gains);
  gains_ = gains;
  filter_alpha_ = 1.0 - std::exp(-2.0 * kPi * gains_.force_filter_hz * dt_);
}

void BwsController::reset(const MotionState& lift, double support_ratio) {
  cmd_ = lift;
  z_a_ = lift.z;
  v_a_ = 0.0;
  z_ref_ = lift.z;
  z_g_ = lift.z;
  v_g_ = 0.0;
  feedforward_trust_ = 0.0;
  beta_ = 0.0;
  ratio_ = ratio_target_ = std::clamp(support_ratio, 0.0, 1.0);
  force_init_ = false;
  mode_ = last_mode_ = LiftMode::Idle;
  braking_ = false;
}

bool BwsController::set_mode(LiftMode mode) {
  // The value may come from a message or a script as an integer.
  const int v = static_cast<int>(mode);
  if (v < static_cast<int>(LiftMode::Idle) || v > static_cast<int>(LiftMode::QuickStop)) return false;
  mode_ = mode;
  return true;
}

bool BwsController::set_beta(double beta) {
  if (!std::isfinite(beta)) return false;
  beta_user_ = std::clamp(beta, 0.0, 1.0);
  return true;
}

bool BwsController::set_support_ratio(double ratio) {
  if (!std::isfinite(ratio)) return false;
  ratio_target_ = std::clamp(ratio, 0.0, 1.0);
  return true;
}

double BwsController::beta_target() const {
  switch (mode_) {
    case LiftMode::ConstantForce: return 0.0;
    case LiftMode::Vcha: return 1.0;
    case LiftMode::Blend: return beta_user_;
    default: return beta_;
  }
}

double BwsController::prediction_feedforward(const TrajectorySample& vcha) const {
  if (!vcha.valid || gains_.prediction_feedforward <= 0.0) return 0.0;
  // Full weight while the trajectory is inside its predicted cycle or only
  // just past it (the next prediction is due: a cycle that runs a little
  // longer than predicted); faded out, C2, once nothing new comes (the subject
  // stopped, or the estimator did), so a repeated last cycle never rocks the
  // lift under a standing subject.
  const double fade = smooth01((vcha.extrapolated_s - kFeedforwardFullPast_s) / kFeedforwardFade_s);
  return smooth01(feedforward_trust_) * (1.0 - fade) * gains_.prediction_feedforward * vcha.v;
}

LiftRequest BwsController::run_law(const ControllerInput& in, double beta_rate, double force_error,
                                   ControllerOutput& out) {
  const ControllerGains& g = gains_;
  const double b = beta_;
  const double w = smooth01((b - g.tracking_blend_start) / (1.0 - g.tracking_blend_start));

  // Admittance part (explicit Euler at the control rate).
  const double dv_a = ((1.0 - w) * force_error - g.admittance_damping_nspm * v_a_) / g.admittance_mass_kg;
  v_a_ += dv_a * dt_;
  const double dz_a = (1.0 - w) * (v_a_ + prediction_feedforward(in.vcha)) +
                      w * (cmd_.v + g.tracking_gain * (cmd_.z - z_a_)) + g.back_calculation_gain * (cmd_.z - z_ref_);
  z_a_ += dz_a * dt_;

  // VCHA part: the trajectory; without one it holds where the lift is.
  double zv = cmd_.z, vv = 0.0, av = 0.0;
  if (in.vcha.valid) {
    zv = in.vcha.z;
    vv = in.vcha.v;
    av = in.vcha.a;
  } else if (b > 0.0) {
    out.vcha_missing = true;
  }
  // Slack guard: VCHA follows the *predicted* CoM with only the pretension
  // stretch, so a pelvis above the prediction slackens the harness. The guard
  // is a second admittance (the force loop's M and D) that regulates the
  // filtered force to slack_guard_n and may only ever *raise* the VCHA path:
  // while the force is above the guard it rides on the path (z_g = zv, same
  // velocity), so it takes over at once, bumplessly, when the force falls.
  if (g.slack_guard_n > 0.0 && force_init_ && std::isfinite(force_f_) && b > 0.0) {
    const double ag = ((g.slack_guard_n - force_f_) - g.admittance_damping_nspm * (v_g_ - vv)) /
                      g.admittance_mass_kg;
    v_g_ += ag * dt_;
    z_g_ += v_g_ * dt_;
    if (z_g_ <= zv) {
      z_g_ = zv;
      v_g_ = vv;
    } else {
      zv = z_g_;
      vv = v_g_;
      av = ag;
      out.slack_guard = true;
    }
  } else {
    z_g_ = zv;
    v_g_ = vv;
  }

  LiftRequest r;
  r.position_m = b * zv + (1.0 - b) * z_a_;
  r.velocity_mps = b * vv + (1.0 - b) * dz_a + beta_rate * (zv - z_a_);
  r.acceleration_mps2 = b * av + (1.0 - b) * dv_a;
  z_ref_ = r.position_m;
  return r;
}

ControllerOutput BwsController::update(const ControllerInput& in) {
  ControllerOutput out;
  const ControllerGains& g = gains_;

  // Load cell: two cascaded first-order low-passes (critically damped second
  // order). The admittance passes the filtered force straight into the
  // requested acceleration, so the request's jerk is the filtered force's
  // derivative / M: the second pole is what keeps load-cell noise from
  // driving the jerk limit, at the low-frequency lag of a single pole.
  // An invalid reading freezes the force loop.
  const bool force_ok = in.force_valid && std::isfinite(in.force_n);
  if (force_ok) {
    if (!force_init_) force_stage_ = force_f_ = in.force_n;
    force_stage_ += filter_alpha_ * (in.force_n - force_stage_);
    force_f_ += filter_alpha_ * (force_stage_ - force_f_);
    force_init_ = true;
  }

  // Entering the law from a non-law mode starts at pure force control on the
  // current lift position (z_ref = z_cmd), from where β ramps: bumpless.
  if (law_mode(mode_) && !law_mode(last_mode_)) {
    beta_ = 0.0;
    z_a_ = z_ref_ = cmd_.z;
    v_a_ = 0.0;
  }
  if (mode_ != last_mode_) braking_ = false;  // a new stopping mode plans its own profile
  last_mode_ = mode_;

  const double beta_before = beta_;
  beta_ = slew(beta_, beta_target(), g.beta_rate_per_s * dt_);
  const double beta_rate = (beta_ - beta_before) / dt_;
  ratio_ = slew(ratio_, ratio_target_, g.ratio_rate_per_s * dt_);
  feedforward_trust_ = slew(feedforward_trust_, in.feedforward_allowed ? 1.0 : 0.0, dt_ / kFeedforwardTrustRamp_s);
  const double force_target = ratio_ * g.body_mass_kg * g.gravity_mps2;
  const double force_error = (force_ok && force_init_) ? force_target - force_f_ : 0.0;

  out.mode = mode_;
  out.support_ratio = ratio_;
  out.force_target_n = force_target;
  out.force_filtered_n = force_f_;

  switch (mode_) {
    case LiftMode::ConstantForce:
    case LiftMode::Vcha:
    case LiftMode::Blend:
      out.desired = run_law(in, beta_rate, force_error, out);
      break;
    case LiftMode::Planned:
      if (in.planned_valid && std::isfinite(in.planned.position_m) && std::isfinite(in.planned.velocity_mps) &&
          std::isfinite(in.planned.acceleration_mps2)) {
        out.desired = in.planned;
        braking_ = false;
        break;
      }
      [[fallthrough]];  // no usable plan sample: stop gently like hold
    case LiftMode::Idle:
    case LiftMode::Hold:
    case LiftMode::QuickStop: {
      if (!braking_) {
        const bool quick = mode_ == LiftMode::QuickStop;
        brake_ = RestProfile(cmd_, quick ? lift_.accel_max_mps2 : std::min(g.hold_accel_mps2, lift_.accel_max_mps2),
                             quick ? lift_.jerk_max_mps3 : std::min(g.hold_jerk_mps3, lift_.jerk_max_mps3));
        brake_t0_ = in.t_s - dt_;  // cmd_ is the state at the end of the previous tick
        braking_ = true;
      }
      const MotionState s = brake_.sample(in.t_s - brake_t0_);
      out.desired = LiftRequest{s.z, s.v, s.a};
      break;
    }
  }
  if (!law_mode(mode_)) {
    // Outside the law the admittance follows the lift, ready for re-entry.
    z_a_ = z_ref_ = cmd_.z;
    v_a_ = 0.0;
  }
  out.beta = beta_;
  return out;
}

void BwsController::commit(const LiftEnvelopeResult& envelope) { cmd_ = envelope.commanded; }

void BwsController::fill(lift_command_t& msg, int64_t utime, const ControllerOutput& out,
                         const LiftEnvelopeResult& env) const {
  msg.utime = utime;
  msg.mode = static_cast<int8_t>(out.mode);
  msg.position_m = env.commanded.z;
  msg.velocity_mps = env.commanded.v;
  msg.acceleration_mps2 = env.commanded.a;
  msg.force_n = out.force_target_n;
  msg.beta = out.beta;
  msg.support_ratio = out.support_ratio;
  msg.limited = env.limited;
}

}  // namespace bws::motion
