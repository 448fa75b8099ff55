#include "motion/safety_envelope.hpp"

#include "bws/lift_command_t.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace bws::motion {

namespace {

constexpr int32_t kPosition = lift_command_t::LIMIT_POSITION;
constexpr int32_t kSpeed = lift_command_t::LIMIT_SPEED;
constexpr int32_t kAccel = lift_command_t::LIMIT_ACCEL;
constexpr int32_t kJerk = lift_command_t::LIMIT_JERK;
constexpr int32_t kForce = lift_command_t::LIMIT_FORCE;
constexpr int kBisections = 48;
// A bound held at the current state's own extent (frozen direction, or a
// state already past a limit) may be met again but not grown; this absorbs
// the rounding of an exactly-equal extent under full braking jerk [m, m/s].
constexpr double kSlack = 1e-12;
// Below this velocity extent [m/s] a braked state counts as at rest.
constexpr double kAtRest = 1e-9;

void require_envelope(double value, const char* field) { require_positive_finite(value, "safety envelope", field); }

// How far the velocity extent of a direction frozen by the force band may
// reach next tick: no further than now while still braking (the slack covers
// the rounding of an exactly equal extent under full braking jerk), and not
// at all once at rest, so the slack cannot accumulate into motion.
double frozen_allowance(double extent_now) { return extent_now > kAtRest ? extent_now + kSlack : 0.0; }

// Linear (gain k) for small errors, sqrt(2 * rate * |e|) beyond: the output
// can be brought to zero by a derivative bounded by `rate` without overshoot.
// Continuous and C1 at the switch (the form ArduPilot's position controller uses).
double sqrt_controller(double error, double k, double rate) {
  const double linear = rate / (k * k);
  const double e = std::fabs(error);
  const double out = e <= linear ? k * e : std::sqrt(2.0 * rate * (e - 0.5 * linear));
  return error < 0.0 ? -out : out;
}

}  // namespace

SafetyEnvelope::SafetyEnvelope(const DeviceConfig& config, double period_s, const EnvelopeTracking& tracking)
    : device_lift_(config.lift),
      device_belt_(config.treadmill),
      lift_(config.lift),
      harness_(config.harness),
      belt_(config.treadmill),
      tracking_(tracking),
      dt_(period_s) {
  validate(config);
  require_envelope(period_s, "period_s");
  require_envelope(tracking.position_gain, "tracking.position_gain");
  require_envelope(tracking.velocity_gain, "tracking.velocity_gain");
  require_envelope(tracking.acceleration_gain, "tracking.acceleration_gain");
  require_envelope(tracking.approach_fraction, "tracking.approach_fraction");
  require_envelope(tracking.position_margin_m, "tracking.position_margin_m");
  require_envelope(tracking.speed_margin_mps, "tracking.speed_margin_mps");
  if (2.0 * tracking.position_margin_m >= lift_.position_max_m - lift_.position_min_m)
    throw Error("safety envelope: tracking.position_margin_m leaves no position range");
  if (tracking.speed_margin_mps >= lift_.speed_max_mps)
    throw Error("safety envelope: tracking.speed_margin_mps is not below lift.speed_max_mps");
  reset(MotionState{std::clamp(lift_.park_position_m, lift_.position_min_m, lift_.position_max_m), 0.0, 0.0});
}

namespace {
void require_within(double value, double device, const char* field, bool upper) {
  if (!std::isfinite(value) || (upper ? value > device : value < device)) {
    throw Error(std::string("safety envelope restriction: ") + field + " (" + std::to_string(value) + ") is " +
                (upper ? "above" : "below") + " the device limit (" + std::to_string(device) + ")");
  }
}
}  // namespace

void SafetyEnvelope::restrict_limits(const OperatingLimits& limits) {
  const LiftLimits& d = device_lift_;
  require_within(limits.position_min_m, d.position_min_m, "position_min_m", false);
  require_within(limits.position_max_m, d.position_max_m, "position_max_m", true);
  require_within(limits.speed_max_mps, d.speed_max_mps, "speed_max_mps", true);
  require_within(limits.treadmill_speed_max_mps, device_belt_.speed_max_mps, "treadmill_speed_max_mps", true);
  require_within(limits.treadmill_accel_max_mps2, device_belt_.accel_max_mps2, "treadmill_accel_max_mps2", true);
  require_envelope(limits.speed_max_mps - tracking_.speed_margin_mps, "speed_max_mps less the speed margin");
  require_envelope(limits.treadmill_speed_max_mps, "treadmill_speed_max_mps");
  require_envelope(limits.treadmill_accel_max_mps2, "treadmill_accel_max_mps2");
  if (!(limits.position_max_m - limits.position_min_m > 4.0 * tracking_.position_margin_m))
    throw Error("safety envelope restriction: position_max_m (" + std::to_string(limits.position_max_m) +
                ") must be above position_min_m (" + std::to_string(limits.position_min_m) + ") by more than the margins");
  lift_.position_min_m = limits.position_min_m;
  lift_.position_max_m = limits.position_max_m;
  lift_.speed_max_mps = limits.speed_max_mps;
  belt_.speed_max_mps = limits.treadmill_speed_max_mps;
  belt_.accel_max_mps2 = limits.treadmill_accel_max_mps2;
}

OperatingLimits SafetyEnvelope::operating_limits() const {
  return OperatingLimits{lift_.position_min_m, lift_.position_max_m, lift_.speed_max_mps, belt_.speed_max_mps,
                         belt_.accel_max_mps2};
}

void SafetyEnvelope::clear_restriction() {
  lift_ = device_lift_;
  belt_ = device_belt_;
}

void SafetyEnvelope::reset(const MotionState& lift, double treadmill_speed_mps) {
  state_ = lift;
  state_.a = std::clamp(state_.a, -lift_.accel_max_mps2, lift_.accel_max_mps2);
  belt_speed_ = std::clamp(treadmill_speed_mps, 0.0, belt_.speed_max_mps);
  have_last_request_ = false;
  last_request_accel_ = 0.0;
}

SafetyEnvelope::TickBounds SafetyEnvelope::tick_bounds(bool freeze_up, bool freeze_down) const {
  const double A = lift_.accel_max_mps2, J = lift_.jerk_max_mps3;
  TickBounds b;
  b.freeze_up = freeze_up;
  b.freeze_down = freeze_down;
  b.up_extent = velocity_extent_up(state_, J);
  b.down_extent = velocity_extent_down(state_, J);
  // A state that already breaks a bound (started outside the range or above
  // the speed, or rounding at a bound) may not make it worse, but is not
  // thrown into full braking either: it is tracked back from where it is.
  const double top = max_position_when_stopping(state_, A, J);
  const double bottom = min_position_when_stopping(state_, A, J);
  b.z_top = std::max(lift_.position_max_m - tracking_.position_margin_m, top + kSlack);
  b.z_bottom = std::min(lift_.position_min_m + tracking_.position_margin_m, bottom - kSlack);
  const double v_lim = lift_.speed_max_mps - tracking_.speed_margin_mps;
  b.v_top = std::max(v_lim, b.up_extent + kSlack);
  b.v_bottom = std::min(-v_lim, b.down_extent - kSlack);
  if (freeze_up) b.v_top = std::min(b.v_top, frozen_allowance(b.up_extent));
  if (freeze_down) b.v_bottom = std::max(b.v_bottom, -frozen_allowance(-b.down_extent));
  return b;
}

double SafetyEnvelope::upward_excess(double j, const TickBounds& b) const {
  const MotionState n = integrate(state_, j, dt_);
  const double J = lift_.jerk_max_mps3;
  return std::max(max_position_when_stopping(n, lift_.accel_max_mps2, J) - b.z_top, velocity_extent_up(n, J) - b.v_top);
}

double SafetyEnvelope::downward_excess(double j, const TickBounds& b) const {
  const MotionState n = integrate(state_, j, dt_);
  const double J = lift_.jerk_max_mps3;
  return std::max(b.z_bottom - min_position_when_stopping(n, lift_.accel_max_mps2, J),
                  b.v_bottom - velocity_extent_down(n, J));
}

int32_t SafetyEnvelope::upward_cause(double j, const TickBounds& b) const {
  const MotionState n = integrate(state_, j, dt_);
  const double J = lift_.jerk_max_mps3;
  int32_t bits = 0;
  if (max_position_when_stopping(n, lift_.accel_max_mps2, J) > b.z_top) bits |= kPosition;
  const double ext = velocity_extent_up(n, J);
  if (ext > b.v_top) bits |= (b.freeze_up && ext > frozen_allowance(b.up_extent)) ? kForce : kSpeed;
  return bits;
}

int32_t SafetyEnvelope::downward_cause(double j, const TickBounds& b) const {
  const MotionState n = integrate(state_, j, dt_);
  const double J = lift_.jerk_max_mps3;
  int32_t bits = 0;
  if (min_position_when_stopping(n, lift_.accel_max_mps2, J) < b.z_bottom) bits |= kPosition;
  const double ext = velocity_extent_down(n, J);
  if (ext < b.v_bottom) bits |= (b.freeze_down && ext < -frozen_allowance(-b.down_extent)) ? kForce : kSpeed;
  return bits;
}

double SafetyEnvelope::tracking_jerk(const LiftRequest& r, double jerk_ff) const {
  // The request is for the end of this tick, so the errors are taken against
  // the state the feed-forward jerk alone would reach there: a request that
  // is feasible and consistent is then reproduced with zero feedback.
  // Nested square-root controllers: each level asks for no more than the next
  // level can undo in time (a linear cascade under jerk saturation winds up
  // and oscillates).
  const double A = lift_.accel_max_mps2, J = lift_.jerk_max_mps3;
  const double frac = tracking_.approach_fraction;
  const MotionState p = integrate(state_, jerk_ff, dt_);
  const double v_des = std::clamp(r.velocity_mps + sqrt_controller(r.position_m - p.z, tracking_.position_gain, frac * A),
                                  -lift_.speed_max_mps, lift_.speed_max_mps);
  const double a_des = std::clamp(r.acceleration_mps2 + sqrt_controller(v_des - p.v, tracking_.velocity_gain, frac * J),
                                  -A, A);
  return jerk_ff + tracking_.acceleration_gain * (a_des - p.a);
}

LiftEnvelopeResult SafetyEnvelope::lift(const LiftRequest& request, double force_n, bool force_valid,
                                        bool patient_attached) {
  LiftEnvelopeResult out;
  const double J = lift_.jerk_max_mps3;

  const char* refusal = nullptr;
  if (!std::isfinite(request.position_m)) refusal = "lift request position_m is not finite";
  else if (!std::isfinite(request.velocity_mps)) refusal = "lift request velocity_mps is not finite";
  else if (!std::isfinite(request.acceleration_mps2)) refusal = "lift request acceleration_mps2 is not finite";

  // Harness-force band: the direction that would make the force worse is frozen.
  const bool force_usable = force_valid && std::isfinite(force_n);
  const TickBounds bounds = tick_bounds(force_usable && force_n > harness_.force_max_n,
                                        force_usable && patient_attached && force_n < harness_.force_min_n);

  double j_des;
  if (refusal != nullptr || (bounds.freeze_up && bounds.up_extent > kAtRest) ||
      (bounds.freeze_down && bounds.down_extent < -kAtRest)) {
    // Brake to rest time-optimally from the last safe (commanded) state.
    const RestProfile brake(state_, lift_.accel_max_mps2, J);
    if (brake.duration() <= 2.0 * dt_) {
      // The rest of the stop is shorter than two ticks. Matching the
      // continuous profile's acceleration each tick would leave a residual
      // velocity it never removes (a creep of ~20 µm/s at high jerk limits);
      // the two-tick deadbeat for tick-constant jerk brings v and a to zero
      // exactly: j1 = -(v + 1.5 a dt) / dt^2, and the next tick's j1 is j2.
      j_des = std::clamp(-(state_.v + 1.5 * state_.a * dt_) / (dt_ * dt_), -J, J);
    } else {
      j_des = (brake.sample(dt_).a - state_.a) / dt_;
    }
    if (refusal != nullptr) {
      out.refused = true;
      out.refusal = refusal;
      ++refused_;
      have_last_request_ = false;
    }
    if (bounds.freeze_up || bounds.freeze_down) out.limited |= kForce;
  } else {
    const LiftRequest r = clip_request(request, bounds, out.limited);
    const double jerk_ff =
        have_last_request_ ? std::clamp((r.acceleration_mps2 - last_request_accel_) / dt_, -J, J) : 0.0;
    last_request_accel_ = r.acceleration_mps2;
    have_last_request_ = true;
    j_des = tracking_jerk(r, jerk_ff);
  }

  const double j = admissible_jerk(j_des, bounds, out.limited);
  state_ = integrate(state_, j, dt_);
  // Rounding can leave the acceleration a hair outside its exact bound.
  const double A = lift_.accel_max_mps2;
  if (std::fabs(state_.a) > A && std::fabs(state_.a) <= A * (1.0 + 1e-12)) state_.a = std::copysign(A, state_.a);
  out.commanded = state_;
  out.jerk_mps3 = j;
  return out;
}

LiftRequest SafetyEnvelope::clip_request(const LiftRequest& request, const TickBounds& bounds, int32_t& limited) const {
  LiftRequest r = request;
  const double A = lift_.accel_max_mps2;
  // Positions are clipped to a range one more margin inside the braking
  // check's, so a request at or beyond an end settles there with the check
  // inactive instead of chattering on it.
  const double z_top = lift_.position_max_m - 2.0 * tracking_.position_margin_m;
  const double z_bottom = lift_.position_min_m + 2.0 * tracking_.position_margin_m;
  if (r.position_m > z_top || r.position_m < z_bottom) {
    if (r.position_m > lift_.position_max_m || r.position_m < lift_.position_min_m) limited |= kPosition;
    // A clipped position keeps no feed-forward that points further out.
    if (r.position_m > z_top) {
      r.velocity_mps = std::min(r.velocity_mps, 0.0);
      r.acceleration_mps2 = std::min(r.acceleration_mps2, 0.0);
    } else {
      r.velocity_mps = std::max(r.velocity_mps, 0.0);
      r.acceleration_mps2 = std::max(r.acceleration_mps2, 0.0);
    }
    r.position_m = std::clamp(r.position_m, z_bottom, z_top);
  }
  if (std::fabs(r.velocity_mps) > lift_.speed_max_mps) {
    limited |= kSpeed;
    r.velocity_mps = std::clamp(r.velocity_mps, -lift_.speed_max_mps, lift_.speed_max_mps);
  }
  if (std::fabs(r.acceleration_mps2) > A) {
    limited |= kAccel;
    r.acceleration_mps2 = std::clamp(r.acceleration_mps2, -A, A);
  }
  if (bounds.freeze_up && (r.position_m > state_.z || r.velocity_mps > 0.0 || r.acceleration_mps2 > 0.0)) {
    limited |= kForce;
    r.position_m = std::min(r.position_m, state_.z);
    r.velocity_mps = std::min(r.velocity_mps, 0.0);
    r.acceleration_mps2 = std::min(r.acceleration_mps2, 0.0);
  }
  if (bounds.freeze_down && (r.position_m < state_.z || r.velocity_mps < 0.0 || r.acceleration_mps2 < 0.0)) {
    limited |= kForce;
    r.position_m = std::max(r.position_m, state_.z);
    r.velocity_mps = std::max(r.velocity_mps, 0.0);
    r.acceleration_mps2 = std::max(r.acceleration_mps2, 0.0);
  }
  return r;
}

double SafetyEnvelope::admissible_jerk(double j_des, const TickBounds& bounds, int32_t& limited) const {
  const double A = lift_.accel_max_mps2, J = lift_.jerk_max_mps3;
  // Jerk and acceleration bounds: exact, linear in j.
  // (An acceleration outside +-A, possible only after reset(), is ramped
  // back at the jerk bound.)
  const double j_max0 = std::clamp((A - state_.a) / dt_, -J, J);
  const double j_min0 = std::clamp((-A - state_.a) / dt_, -J, J);
  double j = std::clamp(j_des, j_min0, j_max0);
  if (j != j_des) limited |= (j_des > j_max0 ? (j_max0 == J ? kJerk : kAccel) : (j_min0 == -J ? kJerk : kAccel));

  // Speed / braking / force-band interval, by bisection on the monotone excesses.
  if (upward_excess(j, bounds) > 0.0) {
    limited |= upward_cause(j, bounds);
    double lo = j_min0, hi = j;
    if (upward_excess(lo, bounds) > 0.0) {
      hi = lo;  // nothing is admissible: brake as hard as the bounds allow
    } else {
      for (int i = 0; i < kBisections; ++i) {
        const double mid = 0.5 * (lo + hi);
        (upward_excess(mid, bounds) > 0.0 ? hi : lo) = mid;
      }
    }
    j = lo;  // the largest admissible jerk (or the hardest braking when none is)
  }
  if (downward_excess(j, bounds) > 0.0) {
    limited |= downward_cause(j, bounds);
    double lo = j, hi = j_max0;
    if (downward_excess(hi, bounds) > 0.0) {
      lo = hi;
    } else {
      for (int i = 0; i < kBisections; ++i) {
        const double mid = 0.5 * (lo + hi);
        (downward_excess(mid, bounds) > 0.0 ? lo : hi) = mid;
      }
    }
    const double j_up_ok = j;
    j = hi;  // the smallest admissible jerk (or the hardest braking when none is)
    // Raising j for the lower side may break the upper side only when both are
    // tight at once (discretisation at a limit); then the direction the state
    // is moving in is the one to stop.
    if (upward_excess(j, bounds) > 0.0 && bounds.up_extent > 0.0 && bounds.up_extent >= -bounds.down_extent)
      j = j_up_ok;
  }
  return j;
}

TreadmillEnvelopeResult SafetyEnvelope::treadmill(double requested_speed_mps) {
  TreadmillEnvelopeResult out;
  double target = requested_speed_mps;
  if (!std::isfinite(target)) {
    out.refused = true;
    out.refusal = "treadmill request speed_mps is not finite";
    ++refused_;
    target = belt_speed_;  // hold the last safe speed
  }
  if (target > belt_.speed_max_mps || target < 0.0) {
    out.limited |= kSpeed;
    target = std::clamp(target, 0.0, belt_.speed_max_mps);
  }
  const double step_max = belt_.accel_max_mps2 * dt_;
  double step = target - belt_speed_;
  if (std::fabs(step) > step_max) {
    out.limited |= kAccel;
    step = std::clamp(step, -step_max, step_max);
  }
  belt_speed_ = std::max(belt_speed_ + step, 0.0);
  out.speed_mps = belt_speed_;
  out.accel_mps2 = step / dt_;
  return out;
}

}  // namespace bws::motion
