#include "session/simulation/lift_session.hpp"

#include "session/simulation/parked_lift.hpp"

#include "core/clock.hpp"
#include "core/error.hpp"
#include "motion/planning/escape_path.hpp"
#include "motion/planning/plan_message.hpp"
#include "session/supervisor/safety_message.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace bws::session {
namespace {

constexpr double kGravity = 9.81;
// Planned moves in the session (docs/planning.md, "Planned moves in the session").
constexpr double kMoveHorizonS = 4.0;      // a phase change or recovery must arrive within this
constexpr double kRestMoveHorizonS = 1.0;  // the rest move: short, so the session ends within its rest time
constexpr double kBeltStoppedMps = 0.01;   // the rest move starts once the belt is this slow
constexpr double kFloorShare = 0.5;        // the zone keeps the harness force above half the support
constexpr double kStartClearanceM = 1e-4;  // a start on the zone's edge is moved this far inside it
constexpr double kStartRoomM = 0.002;      // a lowered zone leaves the start this much room

// A plan's seed: the session seed and the plan counter. Plan 0 (pretension)
// keeps the seed it always had, so sessions without other moves log the same
// bytes as before; the others step a Weyl sequence (the planner forks its own
// streams from this seed, so neighbouring seeds give independent searches).
uint64_t plan_seed(uint64_t session_seed, int32_t plan_id) {
  return session_seed ^ (0x9e3779b97f4a7c15ULL * (static_cast<uint64_t>(plan_id) + 1));
}

// The controller's weight of the VCHA part at blend β (BwsController::run_law):
// below β_track the force loop sets the height, above it the trajectory.
double vcha_weight(double beta, double beta_track) {
  const double x = std::clamp((beta - beta_track) / (1.0 - beta_track), 0.0, 1.0);
  return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
}

// Faults the session itself injects (the sensing and protocol side); every
// other name goes to the plant.
bool session_fault(const std::string& name) {
  return name == "imu_dropout" || name == "prediction_missing" || name == "script_error" ||
         name == "operator_pause" || name == "operator_stop" || name == "operator_resume";
}

}  // namespace

const char* strategy_name(Strategy s) {
  switch (s) {
    case Strategy::ConstantBws: return "constant";
    case Strategy::Vcha: return "vcha";
    case Strategy::Blend: return "blend";
  }
  return "constant";
}

Strategy parse_strategy(const std::string& name) {
  if (name == "constant") return Strategy::ConstantBws;
  if (name == "vcha") return Strategy::Vcha;
  if (name == "blend") return Strategy::Blend;
  throw Error("unknown BWS strategy '" + name + "' (expected constant, vcha or blend)");
}

int8_t request_strategy(Strategy s) {
  return s == Strategy::Vcha    ? session_request_t::STRATEGY_VCHA
         : s == Strategy::Blend ? session_request_t::STRATEGY_BLEND
                                : session_request_t::STRATEGY_CONSTANT;
}

Strategy strategy_of_request(int8_t strategy) {
  return strategy == session_request_t::STRATEGY_VCHA    ? Strategy::Vcha
         : strategy == session_request_t::STRATEGY_BLEND ? Strategy::Blend
                                                         : Strategy::ConstantBws;
}

ScheduledFault parse_scheduled_fault(const std::string& text) {
  const auto at = text.find('@');
  if (at == std::string::npos || at == 0 || at + 1 == text.size())
    throw Error("fault '" + text + "' must read NAME@SECONDS, e.g. load_cell_stuck@20");
  ScheduledFault f;
  f.name = text.substr(0, at);
  const std::string t = text.substr(at + 1);
  char* end = nullptr;
  f.t_s = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || *end != '\0' || !std::isfinite(f.t_s) || f.t_s < 0)
    throw Error("fault '" + text + "': time '" + t + "' is not a non-negative number of seconds");
  return f;
}

LiftSession::LiftSession(const LiftSessionOptions& options, const LiftSubject& subject, uint64_t seed,
                         control::MessageRing& ring)
    : options_(options),
      subject_(subject),
      seed_(seed),
      ring_(ring),
      period_s_(1.0 / options.device.control.rate_hz),
      pelvis_(options.device.harness.rest_length_m, options.gains.harness_stiffness_npm) {
  validate(options_.device);
  if (!options_.make_plant) throw Error("lift session: no plant to run against");
  if (!(options_.support_ratio >= 0.0 && options_.support_ratio <= 1.0))
    throw Error("support ratio " + std::to_string(options_.support_ratio) + " must be within [0, 1]");
  if (!(options_.beta >= 0.0 && options_.beta <= 1.0))
    throw Error("blend beta " + std::to_string(options_.beta) + " must be within [0, 1]");
  std::sort(options_.faults.begin(), options_.faults.end(),
            [](const ScheduledFault& a, const ScheduledFault& b) { return a.t_s < b.t_s; });
  options_.gains.body_mass_kg = subject.mass_kg;

  PlantSetup setup;
  setup.device = options_.device;
  setup.body_mass_kg = subject.mass_kg;
  setup.standing_pelvis_m = subject.standing_pelvis_m;
  setup.initial_lift_m = parked_lift_m(options_.device.harness, subject.standing_pelvis_m);
  setup.seed = seed;
  plant_ = options_.make_plant(setup);
  const std::vector<std::string> names = plant_->fault_names();
  for (const auto& f : options_.faults)
    if (!session_fault(f.name) && std::find(names.begin(), names.end(), f.name) == names.end()) {
      std::string known = "imu_dropout, prediction_missing, script_error, operator_pause, operator_stop, operator_resume";
      for (const auto& n : names) known += ", " + n;
      throw Error("unknown fault '" + f.name + "' (known: " + known + ")");
    }

  LiftLoopConfig lc;
  lc.device = options_.device;
  lc.gains = options_.gains;
  lc.publish_rate_hz = options_.publish_rate_hz;
  loop_ = std::make_unique<LiftLoop>(lc, plant_->lift(), plant_->load_cell(), plant_->treadmill(), ring_);
  planner_ = std::make_unique<planning::LiftPlanner>(options_.device);
}

LiftSession::~LiftSession() = default;

void LiftSession::start(int64_t t_us) {
  plant_->lift().configure();
  plant_->load_cell().configure();
  plant_->treadmill().configure();
  plant_->lift().activate();
  plant_->load_cell().activate();
  plant_->treadmill().activate();
  // Constant BWS needs no predictions; VCHA and the blend are watched for them.
  loop_->assume_predictions_alive(options_.strategy == Strategy::ConstantBws);
  LiftDemand d;
  d.mode = motion::LiftMode::ConstantForce;
  d.support_ratio = options_.support_ratio;
  d.beta = options_.beta;
  d.height_offset_m = options_.height_offset_m;
  loop_->request(d);
  loop_->start(t_us);
  now_us_ = stamp_us_ = t_us;
  publish_request();
  publish_gains();
  plan_pretension(t_us);
}

void LiftSession::set_gains(const motion::ControllerGains& gains) {
  loop_->set_gains(gains);
  publish_gains();
}

namespace {
// The gains BWS_GAINS carries, one table for both directions and the
// comparison, so the message and the controller cannot drift apart.
struct GainField {
  double motion::ControllerGains::*gains;
  double controller_gains_t::*message;
};
constexpr GainField kGainFields[] = {
    {&motion::ControllerGains::harness_stiffness_npm, &controller_gains_t::harness_stiffness_npm},
    {&motion::ControllerGains::admittance_mass_kg, &controller_gains_t::admittance_mass_kg},
    {&motion::ControllerGains::admittance_damping_nspm, &controller_gains_t::admittance_damping_nspm},
    {&motion::ControllerGains::force_filter_hz, &controller_gains_t::force_filter_hz},
    {&motion::ControllerGains::tracking_gain, &controller_gains_t::tracking_gain_per_s},
    {&motion::ControllerGains::beta_rate_per_s, &controller_gains_t::beta_rate_per_s},
    {&motion::ControllerGains::ratio_rate_per_s, &controller_gains_t::ratio_rate_per_s},
    {&motion::ControllerGains::prediction_feedforward, &controller_gains_t::prediction_feedforward},
};
}  // namespace

// Only when they changed: a replay re-applies the recorded gains, and must
// not record them twice.
void LiftSession::publish_gains() {
  const controller_gains_t m = gains_message(loop_->controller().gains(), now_us_);
  bool same = gains_published_;
  for (const GainField& f : kGainFields) same = same && m.*f.message == last_gains_.*f.message;
  if (same) return;
  last_gains_ = m;
  gains_published_ = true;
  ring_.push(m);
}

controller_gains_t gains_message(const motion::ControllerGains& g, int64_t utime) {
  controller_gains_t m{};
  m.utime = utime;
  for (const GainField& f : kGainFields) m.*f.message = g.*f.gains;
  return m;
}

motion::ControllerGains with_recorded_gains(motion::ControllerGains g, const controller_gains_t& m) {
  for (const GainField& f : kGainFields) g.*f.gains = m.*f.message;
  return g;
}

// BWS_REQUEST on every change: what replay re-issues (the commands that follow
// are the engine's answer, which replay recomputes).
void LiftSession::publish_request() {
  session_request_t r{};
  r.utime = now_us_;
  r.strategy = request_strategy(options_.strategy);
  r.support_ratio = options_.support_ratio;
  r.beta = options_.beta;
  r.height_offset_m = options_.height_offset_m;
  r.belt_speed_mps = subject_.speed_mps;
  if (request_published_ && r.strategy == last_request_.strategy && r.support_ratio == last_request_.support_ratio &&
      r.beta == last_request_.beta && r.height_offset_m == last_request_.height_offset_m &&
      r.belt_speed_mps == last_request_.belt_speed_mps)
    return;
  last_request_ = r;
  request_published_ = true;
  ring_.push(r);
}

void LiftSession::plan_pretension(int64_t t_us) {
  const double t_s = static_cast<double>(t_us) * 1e-6;
  const auto& h = options_.device.harness;
  const double k = options_.gains.harness_stiffness_npm;
  const double support_n = std::max(h.pretension_n, options_.support_ratio * subject_.mass_kg * kGravity);
  planning::MoveRequest req;
  req.kind = planning::MoveKind::ParkedToTracking;
  const double z0 = loop_->lift_feedback().position_m;
  req.start = {t_s, z0, 0.0, 0.0};
  req.goal = {0.0, subject_.standing_pelvis_m + h.rest_length_m + support_n / k, 0.0, 0.0};
  req.pelvis = planning::PelvisPath::constant(t_s, t_s + req.max_duration_s + 1.0, subject_.standing_pelvis_m);
  req.max_stretch_m = h.force_max_n / k;
  MoveSpec move;
  move.request = req;
  move.pelvis_source = "standing";
  // Nothing can move before this plan: a refusal ends the session's start.
  const std::string error = plan_and_follow(move);
  if (!error.empty()) throw Error(error);
  plan_ms_ = plan_log_.back().plan_ms;
}

std::string LiftSession::plan_and_follow(const MoveSpec& move) {
  PlanRecord rec;
  rec.id = plan_ids_++;
  rec.kind = move.request.kind;
  rec.made_s = now_s();
  rec.start_s = move.request.start.t_s;
  rec.from_m = move.request.start.z_m;
  rec.to_m = move.request.goal.z_m;
  rec.pelvis_source = move.pelvis_source;
  rec.pelvis_uncertainty_mm = move.uncertainty_m * 1e3;
  rec.force_floor_n = move.force_floor_n;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const planning::LiftPlan plan = planner_->plan(move.request, plan_seed(seed_, rec.id));
    rec.plan_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    rec.duration_s = plan.duration_s();
    rec.iterations = plan.iterations;
    rec.attempts = plan.attempts;
    loop_->follow_plan(plan);
    ring_.push(planning::to_lift_plan_message(plan, rec.id, stamp_us_));
    ++plans_;
  } catch (const Error& e) {
    rec.plan_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    rec.error = e.what();
  }
  plan_log_.push_back(rec);
  return rec.error;
}

void LiftSession::report_refusal(const std::string& text) {
  ring_.push(supervisor::format_request_clip(stamp_us_, loop_->safety_state(), text, options_.device));
}

planning::PelvisForecast LiftSession::forecast() const {
  return pelvis_.predict(now_s(), now_s() + kMoveHorizonS + 1.0, subject_.standing_pelvis_m);
}

LiftSession::Band LiftSession::band(double pelvis_mean_m) const {
  const auto& h = options_.device.harness;
  const double k = options_.gains.harness_stiffness_npm;
  const double base = pelvis_mean_m + h.rest_length_m;
  const double z_constant = base + std::max(h.pretension_n, options_.support_ratio * subject_.mass_kg * kGravity) / k;
  // The trajectory's band: LiftTrajectory puts the attachment at the CoM +
  // rest length + pretension stretch + offset. Without a trajectory yet, VCHA
  // runs as constant BWS (LiftLoop), and so does the band.
  const double z_vcha = base + h.pretension_n / k + options_.height_offset_m;
  double w = 0.0;
  if (walking_ && loop_->trajectory().has_trajectory()) {
    if (options_.strategy == Strategy::Vcha) w = 1.0;
    if (options_.strategy == Strategy::Blend) w = vcha_weight(options_.beta, options_.gains.tracking_blend_start);
  }
  Band b;
  b.z_m = w * z_vcha + (1.0 - w) * z_constant;
  b.force_n = std::max(0.0, k * (b.z_m - base));
  return b;
}

planning::LiftLimits LiftSession::lift_limits() const {
  const auto& l = options_.device.lift;
  return {l.speed_max_mps, l.accel_max_mps2, l.jerk_max_mps3};
}

LiftSession::MoveSpec LiftSession::zone_move(planning::MoveKind kind, double goal_z_m, const planning::PelvisForecast& f,
                                             double force_floor_n) const {
  const auto& h = options_.device.harness;
  const double k = options_.gains.harness_stiffness_npm;
  const motion::MotionState& cmd = loop_->last_command().commanded;
  MoveSpec m;
  m.request.kind = kind;
  m.request.start = {now_s(), cmd.z, cmd.v, cmd.a};
  m.request.goal = {0.0, goal_z_m, 0.0, 0.0};
  m.request.max_duration_s = kMoveHorizonS;
  m.pelvis_source = planning::pelvis_source_name(f.source);
  m.uncertainty_m = f.uncertainty_m;
  // The planner's slack zone keeps z >= pelvis + rest + slack margin. Raising
  // the pelvis path by floor/k + uncertainty makes it keep the force floor even
  // where the real pelvis is that much higher than forecast. A start that is
  // already below the raised zone (a hold let the force sag) lowers the floor
  // to what the start has, with kStartRoomM to spare (a zone edge through
  // the start that rises faster than the lift can accelerate has no
  // solution), down to the forecast less its uncertainty: the move then
  // climbs out of it.
  // The start's room is not its height over the zone at t0 but the least
  // height over it of the highest path the lift can take from the start
  // (escape_path.hpp): a lift moving down while the pelvis rises needs room to
  // turn round, and a zone that leaves it less is one no plan can keep
  // (docs/planning.md, "Doomed starts").
  const double margin = planner_->check_margin_m(f.path) + kStartClearanceM;
  const planning::LiftLimits limits = lift_limits();
  const planning::LiftState s0{now_s(), cmd.z, cmd.v, cmd.a};
  const double room =
      planning::clearance_above(s0, limits, [&](double t) {
        return f.path.height_at(t) + h.rest_length_m + h.slack_margin_m + margin;
      }).min_m;
  const double shift =
      std::clamp(std::min(force_floor_n / k + f.uncertainty_m, room - kStartRoomM), -f.uncertainty_m, h.force_max_n / k);
  m.force_floor_n = std::max(0.0, k * (shift - f.uncertainty_m));
  std::vector<planning::PelvisSample> raised = f.path.samples();
  for (auto& s : raised) s.height_m += shift;
  m.request.pelvis = planning::PelvisPath(std::move(raised));
  // Over-lift: below force_max where the real pelvis is lower than forecast;
  // a start above that (it cannot be, the envelope keeps force_max) is kept
  // inside so that the planner names the goal rather than the start.
  const double over = h.force_max_n / k - f.uncertainty_m - shift;
  // Likewise over the lowest path the lift can take from the start.
  const double above_pelvis =
      -planning::clearance_below(s0, limits, [&](double t) { return f.path.height_at(t); }).min_m;
  m.request.max_stretch_m = std::max(over, above_pelvis - h.rest_length_m - shift + margin);
  return m;
}

bool LiftSession::change_request(const std::function<void()>& mutate, const std::function<std::string()>& what,
                                 ChangeKind kind) {
  const bool can_plan =
      kind == ChangeKind::BandMove && walking_ && !ending_ && loop_->safety_state() == supervisor::SafeState::Normal;
  const LiftSessionOptions before_options = options_;
  planning::PelvisForecast f;
  Band before;
  if (can_plan) {
    f = forecast();
    before = band(f.mean_m);
  }
  mutate();
  if (can_plan) {
    const Band after = band(f.mean_m);
    if (std::abs(after.z_m - before.z_m) > kBandChangeM) {
      const MoveSpec move = zone_move(planning::MoveKind::PhaseChange, after.z_m, f,
                                      kFloorShare * std::min(before.force_n, after.force_n));
      const std::string error = plan_and_follow(move);
      if (!error.empty()) {
        // A band move that cannot be planned is not made at all: the lift
        // stays on its band and the request is refused.
        options_ = before_options;
        report_refusal("session request refused: " + what() + ": " + error);
        return false;
      }
    }
  }
  apply_request();
  publish_request();
  return true;
}

void LiftSession::on_walker_sample(double t_s, double com_height_m) {
  plant_->on_walker_sample(t_s, com_height_m);  // the simulated world only; the engine never reads it
  // Messages made here carry the sample's time: the session log is in time order.
  stamp_us_ = std::max(now_us_, seconds_to_us(t_s));
  if (loop_->ticks() > 0) {
    const devices::ForceReading& f = loop_->force();
    if (f.status == 0) pelvis_.add_tracking(now_s(), loop_->lift_feedback().position_m, f.force_n);
  }
  service_moves();
  if (walking_ || ending_ || t_s < subject_.stand_s) return;
  walking_ = true;
  apply_request();
}

void LiftSession::apply_request() {
  // Constant BWS needs no predictions; VCHA and the blend are watched for them.
  loop_->assume_predictions_alive(options_.strategy == Strategy::ConstantBws);
  if (!walking_ || ending_) return;
  LiftDemand d = loop_->requested();
  d.mode = options_.strategy == Strategy::Vcha    ? motion::LiftMode::Vcha
           : options_.strategy == Strategy::Blend ? motion::LiftMode::Blend
                                                  : motion::LiftMode::ConstantForce;
  d.support_ratio = options_.support_ratio;
  d.beta = options_.beta;
  d.height_offset_m = options_.height_offset_m;
  d.treadmill_mps = subject_.speed_mps;
  loop_->request(d);
}

void LiftSession::set_strategy(Strategy s) {
  // Strategy and β are the control law's own blend (docs/motion.md): both
  // parts run all the time and the change is bumpless. VCHA's "band" is the
  // moving CoM trajectory, not a height a planned move could end at: planning
  // constant BWS -> VCHA to a fixed height inside a zone that moves with the
  // pelvis was refused (and the study's VCHA condition with it).
  change_request([&] { options_.strategy = s; }, [&] { return std::string("strategy ") + strategy_name(s); },
                 ChangeKind::ControlLaw);
}

void LiftSession::set_support_ratio(double r) {
  if (!(r >= 0.0 && r <= 1.0)) throw Error("support ratio " + std::to_string(r) + " must be within [0, 1]");
  change_request([&] { options_.support_ratio = r; }, [&] { return "support ratio " + planning::format_number(r); },
                 ChangeKind::BandMove);
}

void LiftSession::set_beta(double beta) {
  if (!(beta >= 0.0 && beta <= 1.0)) throw Error("blend beta " + std::to_string(beta) + " must be within [0, 1]");
  change_request([&] { options_.beta = beta; }, [&] { return "blend beta " + planning::format_number(beta); },
                 ChangeKind::ControlLaw);
}

void LiftSession::set_height_offset(double m) {
  if (!std::isfinite(m)) throw Error("height offset must be a finite number of metres");
  change_request([&] { options_.height_offset_m = m; }, [&] { return "height offset " + planning::format_number(m) + " m"; },
                 ChangeKind::BandMove);
}

void LiftSession::set_belt_speed(double mps) {
  if (!(mps >= 0.0 && std::isfinite(mps))) throw Error("belt speed " + std::to_string(mps) + " must be >= 0 m/s");
  change_request([&] { subject_.speed_mps = mps; }, [&] { return "belt speed " + planning::format_number(mps) + " m/s"; },
                 ChangeKind::ControlLaw);
}

void LiftSession::on_imu_samples(int64_t t_us, const std::array<bool, kNumSegments>& valid) {
  if (imus_dropped_) return;
  for (int k = 0; k < kNumSegments; ++k)
    if (valid[static_cast<size_t>(k)]) loop_->on_imu_sample(static_cast<Segment>(k), t_us);
}

void LiftSession::on_cycle_end(int64_t t_us) {
  loop_->on_cycle_end(t_us);
  pelvis_.add_cycle_end(static_cast<double>(t_us) * 1e-6);
}

void LiftSession::on_prediction(const com_prediction_t& prediction, double cycle_start_s, int64_t t_us) {
  if (!predictions_dropped_ && loop_->on_prediction(prediction, cycle_start_s, t_us))
    pelvis_.set_prediction(prediction, cycle_start_s);
}

void LiftSession::apply_due_faults(double t_s) {
  while (next_fault_ < options_.faults.size() && options_.faults[next_fault_].t_s <= t_s) {
    const std::string& name = options_.faults[next_fault_++].name;
    if (name == "imu_dropout") imus_dropped_ = true;
    else if (name == "prediction_missing") predictions_dropped_ = true;
    else if (name == "script_error") loop_->set_script_health(true, static_cast<int64_t>(t_s * 1e6));
    else if (name == "operator_pause") loop_->operator_pause();
    else if (name == "operator_stop") loop_->operator_stop();
    else if (name == "operator_resume") loop_->operator_resume();
    else plant_->inject(name);
    applied_faults_.push_back(name);
    if (!faulted_) {
      faulted_ = true;
      fault_lift_m_ = plant_->true_lift_position_m();
      fault_floor_m_ = fault_lift_m_;
      for (double z : floor_bucket_m_)
        if (z > 0.0) fault_floor_m_ = std::min(fault_floor_m_, z);
    }
  }
}

void LiftSession::tick(int64_t t_us) {
  now_us_ = stamp_us_ = t_us;
  const double t_s = static_cast<double>(t_us) * 1e-6;
  apply_due_faults(t_s);
  loop_->set_bus_off(plant_->bus_off());
  plant_->receive();
  loop_->tick(t_us);
  plant_->advance(period_s_);
  // Leaving hold for normal: the recovery move is planned at the next
  // between-ticks service (never here, in the tick).
  const supervisor::SafeState state = loop_->safety_state();
  if (last_state_ >= supervisor::SafeState::Hold && state == supervisor::SafeState::Normal) recovery_pending_ = true;
  last_state_ = state;

  const double f = plant_->true_harness_force_n();
  if (walking_ && !ending_) {
    min_force_n_ = std::min(min_force_n_, f);
    if (options_.strategy == Strategy::ConstantBws && loop_->safety_state() == supervisor::SafeState::Normal &&
        !loop_->following_plan()) {
      const double e = f - options_.support_ratio * subject_.mass_kg * kGravity;
      sum_sq_force_truth_ += e * e;
      ++n_force_truth_;
    }
  }
  const double z = plant_->true_lift_position_m();
  if (!faulted_) {
    // Sliding minimum over the last 2 s in 100 ms buckets (no allocation).
    const int64_t bucket = t_us / 100000;
    auto& slot = floor_bucket_m_[static_cast<size_t>(bucket % kFloorBuckets)];
    if (bucket != floor_bucket_index_) {
      slot = z;
      floor_bucket_index_ = bucket;
    }
    slot = std::min(slot, z);
  }
  if (faulted_) {
    lowest_lift_drop_m_ = std::max(lowest_lift_drop_m_, fault_floor_m_ - z);
    lowest_below_fault_m_ = std::max(lowest_below_fault_m_, fault_lift_m_ - z);
    min_force_after_fault_n_ = std::min(min_force_after_fault_n_, f);
  }
}

void LiftSession::end(int64_t) {
  if (ending_) return;
  ending_ = true;
  LiftDemand d = loop_->requested();
  d.treadmill_mps = 0.0;
  loop_->request(d);
  rest_ = Rest::WaitBelt;  // the lift keeps its support until the belt has stopped
}

void LiftSession::service_moves() {
  if (loop_->safety_state() != supervisor::SafeState::Normal) return;
  if (recovery_pending_) {
    recovery_pending_ = false;
    if (rest_ == Rest::Moving) rest_ = Rest::WaitBelt;  // the hold cut the rest move: plan it again
    if (!ending_) {
      // Back to the band of the current request (standing: the constant-BWS
      // band over the standing estimate).
      const planning::PelvisForecast f = forecast();
      const Band to = band(f.mean_m);
      const std::string error =
          plan_and_follow(zone_move(planning::MoveKind::RecoveryAfterHold, to.z_m, f, kFloorShare * to.force_n));
      if (!error.empty())
        report_refusal("lift recovery after hold not planned: " + error +
                       "; the requested mode resumes from where the lift is (bumpless)");
    }
  }
  if (rest_ != Rest::WaitBelt || std::abs(loop_->treadmill_feedback().speed_mps) >= kBeltStoppedMps) return;
  // Back to rest with the patient attached: the parked height over the
  // standing pelvis (harness just taut), the slack zone from the standing
  // pelvis (the patient stands once the belt has stopped). A lift that is
  // lower than that zone (the patient still lower than standing: the
  // simulated walker keeps stepping when the belt stops) lowers the zone to
  // what the start clears, instead of refusing to bring the lift to rest.
  const auto& h = options_.device.harness;
  const motion::MotionState& cmd = loop_->last_command().commanded;
  const planning::PelvisPath standing =
      planning::PelvisPath::constant(now_s(), now_s() + kRestMoveHorizonS + 1.0, subject_.standing_pelvis_m);
  // What the start clears: the least height of the highest path from it
  // (a lift still moving down needs room to stop; see zone_move).
  const double below = h.rest_length_m + h.slack_margin_m + planner_->check_margin_m(standing) + kStartClearanceM;
  const double clear =
      planning::clearance_above({now_s(), cmd.z, cmd.v, cmd.a}, lift_limits(), [&](double) { return below; }).min_m;
  const double pelvis_m = std::min(subject_.standing_pelvis_m, clear);
  MoveSpec move;
  move.request.kind = planning::MoveKind::ToRest;
  move.request.start = {now_s(), cmd.z, cmd.v, cmd.a};
  move.request.goal = {0.0, parked_lift_m(h, subject_.standing_pelvis_m), 0.0, 0.0};
  move.request.pelvis = planning::PelvisPath::constant(now_s(), now_s() + kRestMoveHorizonS + 1.0, pelvis_m);
  move.request.max_stretch_m = h.force_max_n / options_.gains.harness_stiffness_npm;
  move.request.max_duration_s = kRestMoveHorizonS;
  move.pelvis_source = pelvis_m < subject_.standing_pelvis_m ? "standing_lowered" : "standing";
  const std::string error = plan_and_follow(move);
  // Whether the plan runs or not, the lift holds afterwards: at rest when the
  // plan has ended, where it is when it was refused.
  LiftDemand d = loop_->requested();
  d.mode = motion::LiftMode::Hold;
  d.treadmill_mps = 0.0;
  loop_->request(d);
  rest_ = error.empty() ? Rest::Moving : Rest::Holding;
  if (!error.empty()) report_refusal("lift move to rest not planned: " + error + "; the lift holds where it is");
}

nlohmann::json LiftSession::summary() const {
  nlohmann::json plan_log = nlohmann::json::array();
  for (const PlanRecord& p : plan_log_) {
    nlohmann::json r = {{"id", p.id},
                        {"kind", planning::move_kind_name(p.kind)},
                        {"made_s", p.made_s},
                        {"start_s", p.start_s},
                        {"duration_s", p.duration_s},
                        {"from_m", p.from_m},
                        {"to_m", p.to_m},
                        {"iterations", p.iterations},
                        {"attempts", p.attempts},
                        {"plan_ms", p.plan_ms},
                        {"pelvis_source", p.pelvis_source},
                        {"pelvis_uncertainty_mm", p.pelvis_uncertainty_mm},
                        {"force_floor_n", p.force_floor_n}};
    if (!p.error.empty()) r["error"] = p.error;
    plan_log.push_back(r);
  }
  const TrackingStats& s = loop_->stats();
  const double bw_n = subject_.mass_kg * kGravity;
  auto finite_or_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j = {
      {"strategy", strategy_name(options_.strategy)},
      {"support_ratio", options_.support_ratio},
      {"beta", options_.strategy == Strategy::Blend ? options_.beta : options_.strategy == Strategy::Vcha ? 1.0 : 0.0},
      // As it ended (BWS_GAINS has every change).
      {"prediction_feedforward", loop_->controller().gains().prediction_feedforward},
      {"device", options_.device.name},
      {"control_rate_hz", options_.device.control.rate_hz},
      {"plans", plans_},
      {"pretension_plan_ms", plan_ms_},
      {"plan_log", plan_log},
      {"vcha_lift_error_rms_mm", finite_or_null(s.position_rmse_mm())},
      {"vcha_lift_error_max_mm", s.max_position_error_m * 1e3},
      {"force_error_rms_n", finite_or_null(s.force_rmse_n())},
      {"force_error_rms_pct_bw", finite_or_null(100.0 * s.force_rmse_n() / bw_n)},
      {"true_force_error_rms_pct_bw",
       finite_or_null(n_force_truth_ ? 100.0 * std::sqrt(sum_sq_force_truth_ / n_force_truth_) / bw_n : std::nan(""))},
      {"min_harness_force_walking_n", finite_or_null(min_force_n_ < 1e299 ? min_force_n_ : std::nan(""))},
      {"envelope_clipped_ticks", s.clipped_ticks},
      {"refused_predictions", loop_->refused_predictions()},
      {"final_safety_state", supervisor::safe_state_name(loop_->safety_state())},
      // The loop's own stalls, which the watchdogs leave out of sensor ages
      // (session/supervisor/watched_time.hpp): zero in a simulated session.
      {"loop_stalls", loop_->supervisor().loop_stalls()},
      {"longest_tick_gap_ms", static_cast<double>(loop_->supervisor().longest_tick_gap_us()) * 1e-3},
      {"faults", applied_faults_},
  };
  if (faulted_) {
    j["lift_drop_after_fault_mm"] = lowest_lift_drop_m_ * 1e3;  // below the gait trough of the 2 s before the fault
    j["lift_drop_below_fault_position_mm"] = lowest_below_fault_m_ * 1e3;
    j["min_force_after_fault_n"] = min_force_after_fault_n_;
  }
  return j;
}

}  // namespace bws::session
