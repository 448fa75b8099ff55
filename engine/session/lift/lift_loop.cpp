#include "session/lift/lift_loop.hpp"

#include "bws/harness_force_t.hpp"
#include "bws/lift_state_t.hpp"
#include "bws/treadmill_t.hpp"
#include "core/clock.hpp"
#include "motion/prediction_check.hpp"
#include "session/control/publisher.hpp"

#include <algorithm>
#include <cmath>

namespace bws::session {
namespace {

using motion::LiftMode;
using supervisor::SafeState;

}  // namespace

double TrackingStats::position_rmse_mm() const {
  return n_position ? 1e3 * std::sqrt(sum_sq_position_m2 / static_cast<double>(n_position)) : std::nan("");
}
double TrackingStats::force_rmse_n() const {
  return n_force ? std::sqrt(sum_sq_force_n2 / static_cast<double>(n_force)) : std::nan("");
}

void install_safety_formatters(control::Publisher& publisher, const DeviceConfig& config) {
  // The config is copied into each handler: the publisher thread must not
  // read an object the session may destroy first.
  publisher.on_record(kTransitionRecord, [config](control::Publisher& p, const control::MessageRing::View& v) {
    p.emit(supervisor::format_transition(v.record<supervisor::Transition>(), config), v.utime);
  });
  publisher.on_record(kStateRecord, [config](control::Publisher& p, const control::MessageRing::View& v) {
    p.emit(supervisor::format_state(v.record<supervisor::StateSnapshot>(), config), v.utime);
  });
  publisher.on_record(kClipRecord, [config](control::Publisher& p, const control::MessageRing::View& v) {
    const ClipRecord c = v.record<ClipRecord>();
    p.emit(supervisor::format_envelope_clip(v.utime, c.state, c.limited, c.treadmill_limited, config), v.utime);
  });
}

LiftLoop::LiftLoop(const LiftLoopConfig& config, devices::LiftDrive& lift, devices::LoadCell& load_cell,
                   devices::TreadmillDrive& treadmill, control::MessageRing& ring)
    : config_(config),
      lift_(lift),
      load_cell_(load_cell),
      treadmill_(treadmill),
      ring_(ring),
      supervisor_(config.device),
      controller_(config.gains, config.device.lift, 1.0 / config.device.control.rate_hz),
      envelope_(config.device, 1.0 / config.device.control.rate_hz),
      trajectory_(motion::trajectory_config(config.device, config.gains.harness_stiffness_npm)),
      safety_schedule_(config.safety_report_hz),
      publish_period_us_(seconds_to_us(1.0 / config.publish_rate_hz)),
      period_s_(1.0 / config.device.control.rate_hz) {
  if (!(config.publish_rate_hz > 0.0 && config.publish_rate_hz <= config.device.control.rate_hz))
    throw Error("lift loop: publish rate " + std::to_string(config.publish_rate_hz) +
                " Hz must be in (0, control rate " + std::to_string(config.device.control.rate_hz) + " Hz]");
  if (!(config.belt_request_period_s >= period_s_ && std::isfinite(config.belt_request_period_s)))
    throw Error("lift loop: belt request period " + std::to_string(config.belt_request_period_s) +
                " s must be at least one control period (" + std::to_string(period_s_) + " s)");
}

void LiftLoop::start(int64_t t_us) {
  lift_fb_ = lift_.read();
  belt_fb_ = treadmill_.read();
  const motion::MotionState at{lift_fb_.position_m, 0.0, 0.0};
  controller_.reset(at, request_.support_ratio);
  envelope_.reset(at, belt_fb_.speed_mps);
  belt_demand_mps_ = belt_fb_.speed_mps;
  belt_slew_mps2_ = config_.device.treadmill.accel_max_mps2;
  next_publish_us_ = t_us;
  inputs_.t_us = t_us;
}

void LiftLoop::request(const LiftDemand& d) {
  if (d.treadmill_mps != request_.treadmill_mps)
    belt_slew_mps2_ = std::abs(d.treadmill_mps - belt_demand_mps_) / config_.belt_request_period_s;
  request_ = d;
}

void LiftLoop::follow_plan(const planning::LiftPlan& plan) {
  plan_sampler_.reset();
  plan_ = std::make_unique<planning::LiftPlan>(plan);
  plan_sampler_ = std::make_unique<planning::PlanSampler>(*plan_);
}

bool LiftLoop::on_prediction(const com_prediction_t& prediction, double cycle_start_s, int64_t t_us) {
  try {
    trajectory_.push(prediction, cycle_start_s);  // checks plausibility; unchanged when refused
  } catch (const Error&) {
    // The refusal text is for humans; the supervisor needs the fact. The
    // session logs the prediction itself, so nothing is lost.
    inputs_.last_refused_prediction_us = t_us;
    ++refused_predictions_;
    return false;
  }
  inputs_.last_prediction_us = t_us;
  return true;
}

LiftMode LiftLoop::mode_for_state() const {
  switch (supervisor_.state()) {
    case SafeState::Normal:
      if (plan_sampler_) return LiftMode::Planned;
      // VCHA with no trajectory yet runs as constant BWS until the first prediction.
      if (request_.mode == LiftMode::Vcha && !trajectory_.has_trajectory()) return LiftMode::ConstantForce;
      return request_.mode;
    case SafeState::Degrade: return LiftMode::ConstantForce;  // current height under force control
    case SafeState::Hold: return LiftMode::Hold;
    case SafeState::Stop: return LiftMode::QuickStop;
  }
  return LiftMode::Hold;
}

void LiftLoop::tick(int64_t t_us) {
  ++ticks_;
  const double t_s = static_cast<double>(t_us) * 1e-6;
  lift_fb_ = lift_.read();
  force_ = load_cell_.read();
  belt_fb_ = treadmill_.read();

  inputs_.t_us = t_us;
  inputs_.lift = lift_fb_;
  inputs_.treadmill = belt_fb_;
  inputs_.force = force_;
  if (imus_alive_) inputs_.imu_last_sample_us.fill(t_us);
  if (script_alive_) inputs_.script_heartbeat_us = t_us;
  if (predictions_alive_) inputs_.last_prediction_us = t_us;
  inputs_.operator_resume = resume_requested_;
  supervisor_.tick(inputs_);
  inputs_.operator_resume = inputs_.operator_pause = inputs_.operator_stop = false;  // the supervisor latches them
  resume_requested_ = false;
  supervisor::Transition tr;
  while (supervisor_.pop_transition(tr)) ring_.push_record(kTransitionRecord, tr, tr.t_us);

  const SafeState state = supervisor_.state();
  if (state != applied_state_) {
    if (state >= SafeState::Hold) plan_sampler_.reset();  // a safe state ends any planned move
    if (state == SafeState::Stop) {
      lift_.quick_stop();
      treadmill_.write(0.0);
    }
    applied_state_ = state;
  }
  const LiftMode mode = mode_for_state();
  controller_.set_mode(mode);
  if (state == SafeState::Normal) {
    controller_.set_support_ratio(request_.support_ratio);
    controller_.set_beta(request_.beta);
    if (request_.height_offset_m != trajectory_.height_offset()) trajectory_.set_height_offset(request_.height_offset_m);
  }

  motion::ControllerInput in;
  in.t_s = t_s;
  in.force_n = force_.force_n;
  in.force_valid = force_.status == 0 && std::isfinite(force_.force_n);
  in.vcha = trajectory_.sample(t_s);
  in.feedforward_allowed = state == SafeState::Normal;  // a safe state relies on the load cell alone
  if (plan_sampler_) {
    const planning::LiftState s = plan_sampler_->sample(t_s);
    in.planned = {s.z_m, s.v_mps, s.a_mps2};
    in.planned_valid = true;
    if (plan_sampler_->finished()) plan_sampler_.reset();
  }
  out_ = controller_.update(in);
  env_ = envelope_.lift(out_.desired, force_.force_n, in.force_valid, config_.patient_attached);
  controller_.commit(env_);
  if (state != SafeState::Stop) lift_.write({env_.commanded.z, env_.commanded.v, env_.commanded.a});

  double belt_target = 0.0;  // hold and stop: the belt ramps down at the envelope's limit
  if (state < SafeState::Hold) {
    const double step = belt_slew_mps2_ * period_s_;
    const double to_go = request_.treadmill_mps - belt_demand_mps_;
    belt_demand_mps_ = std::abs(to_go) <= step ? request_.treadmill_mps : belt_demand_mps_ + std::copysign(step, to_go);
    belt_target = belt_demand_mps_;
  }
  const motion::TreadmillEnvelopeResult belt = envelope_.treadmill(belt_target);
  if (state != SafeState::Stop) treadmill_.write(belt.speed_mps);
  if (state >= SafeState::Hold) {
    // A resume starts from the belt's speed, toward the request at the limit.
    belt_demand_mps_ = belt.speed_mps;
    belt_slew_mps2_ = config_.device.treadmill.accel_max_mps2;
  }

  if (state == SafeState::Normal && !plan_sampler_) score(lift_fb_);
  report_safety(t_us, belt);
  if (t_us >= next_publish_us_) {
    publish(t_us, belt);
    next_publish_us_ += publish_period_us_;
    if (next_publish_us_ <= t_us) next_publish_us_ = t_us + publish_period_us_;
  }
}

void LiftLoop::score(const devices::LiftFeedback& fb) {
  if (env_.limited) ++stats_.clipped_ticks;
  if (out_.mode == LiftMode::Vcha && out_.beta > 0.999 && fb.fresh) {
    const double e = env_.commanded.z - fb.position_m;
    stats_.sum_sq_position_m2 += e * e;
    ++stats_.n_position;
    stats_.max_position_error_m = std::max(stats_.max_position_error_m, std::abs(e));
  }
  if (out_.mode == LiftMode::ConstantForce && out_.beta < 0.001 && force_.fresh && force_.status == 0) {
    const double e = force_.force_n - out_.force_target_n;
    stats_.sum_sq_force_n2 += e * e;
    ++stats_.n_force;
    stats_.max_force_error_n = std::max(stats_.max_force_error_n, std::abs(e));
  }
}

void LiftLoop::report_safety(int64_t t_us, const motion::TreadmillEnvelopeResult& belt) {
  if (env_.limited != last_limited_ || belt.limited != last_belt_limited_) {
    ring_.push_record(kClipRecord, ClipRecord{env_.limited, belt.limited, supervisor_.state()}, t_us);
    last_limited_ = env_.limited;
    last_belt_limited_ = belt.limited;
  }
  if (safety_schedule_.due(t_us)) ring_.push_record(kStateRecord, supervisor_.snapshot(), t_us);
}

void LiftLoop::publish(int64_t t_us, const motion::TreadmillEnvelopeResult& belt) {
  controller_.fill(cmd_msg_, t_us, out_, env_);
  ring_.push(cmd_msg_);

  lift_state_t s{};
  s.utime = t_us;
  s.mode = static_cast<int8_t>(out_.mode);
  s.position_m = lift_fb_.position_m;
  s.velocity_mps = lift_fb_.velocity_mps;
  s.acceleration_mps2 = env_.commanded.a;  // the drive reports no acceleration; the commanded one
  s.force_n = force_.force_n;
  s.beta = out_.beta;
  s.support_ratio = out_.support_ratio;
  s.following_error_m = env_.commanded.z - lift_fb_.position_m;
  s.drive_state = static_cast<int8_t>(lift_fb_.state);
  s.statusword = lift_fb_.statusword;
  s.error_code = lift_fb_.error_code;
  s.homed = lift_fb_.homed;
  ring_.push(s);

  harness_force_t f{};
  f.utime = t_us;
  f.force_n = force_.force_n;
  f.raw_counts = force_.raw_counts;
  f.status = force_.status;
  ring_.push(f);

  treadmill_t b{};
  b.utime = t_us;
  b.commanded_speed_mps = belt.speed_mps;
  b.actual_speed_mps = belt_fb_.speed_mps;
  b.commanded_accel_mps2 = belt.accel_mps2;
  b.drive_state = static_cast<int8_t>(belt_fb_.state);
  b.running = belt_fb_.state == devices::DriveState::OperationEnabled;
  ring_.push(b);
}

}  // namespace bws::session
