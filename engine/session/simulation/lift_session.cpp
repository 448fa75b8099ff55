#include "session/simulation/lift_session.hpp"

#include "core/error.hpp"
#include "motion/planning/plan_message.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace bws::session {
namespace {

constexpr double kGravity = 9.81;
constexpr double kTautAboveMarginM = 0.001;  // parked: harness just taut, 1 mm above the slack zone


// Faults the session itself injects (the sensing and protocol side); every
// other name goes to the plant.
bool session_fault(const std::string& name) {
  return name == "imu_dropout" || name == "prediction_missing" || name == "script_error" ||
         name == "operator_pause" || name == "operator_stop";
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
    : options_(options), subject_(subject), seed_(seed), ring_(ring), period_s_(1.0 / options.device.control.rate_hz) {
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
  setup.initial_lift_m = subject.standing_pelvis_m + options_.device.harness.rest_length_m +
                         options_.device.harness.slack_margin_m + kTautAboveMarginM;
  setup.seed = seed;
  plant_ = options_.make_plant(setup);
  const std::vector<std::string> names = plant_->fault_names();
  for (const auto& f : options_.faults)
    if (!session_fault(f.name) && std::find(names.begin(), names.end(), f.name) == names.end()) {
      std::string known = "imu_dropout, prediction_missing, script_error, operator_pause, operator_stop";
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
  now_us_ = t_us;
  publish_request();
  plan_pretension(t_us);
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
  const auto t0 = std::chrono::steady_clock::now();
  const planning::LiftPlan plan = planner_->plan(req, seed_ ^ 0x9e3779b97f4a7c15ULL);
  plan_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  loop_->follow_plan(plan);
  ring_.push(planning::to_lift_plan_message(plan, plans_++, t_us));
}

void LiftSession::on_walker_sample(double t_s, double com_height_m) {
  plant_->on_walker_sample(t_s, com_height_m);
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
  options_.strategy = s;
  apply_request();
  publish_request();
}

void LiftSession::set_support_ratio(double r) {
  if (!(r >= 0.0 && r <= 1.0)) throw Error("support ratio " + std::to_string(r) + " must be within [0, 1]");
  options_.support_ratio = r;
  apply_request();
  publish_request();
}

void LiftSession::set_beta(double beta) {
  if (!(beta >= 0.0 && beta <= 1.0)) throw Error("blend beta " + std::to_string(beta) + " must be within [0, 1]");
  options_.beta = beta;
  apply_request();
  publish_request();
}

void LiftSession::set_height_offset(double m) {
  if (!std::isfinite(m)) throw Error("height offset must be a finite number of metres");
  options_.height_offset_m = m;
  apply_request();
  publish_request();
}

void LiftSession::set_belt_speed(double mps) {
  if (!(mps >= 0.0 && std::isfinite(mps))) throw Error("belt speed " + std::to_string(mps) + " must be >= 0 m/s");
  subject_.speed_mps = mps;
  apply_request();
  publish_request();
}

void LiftSession::on_imu_samples(int64_t t_us, const std::array<bool, kNumSegments>& valid) {
  if (imus_dropped_) return;
  for (int k = 0; k < kNumSegments; ++k)
    if (valid[static_cast<size_t>(k)]) loop_->on_imu_sample(static_cast<Segment>(k), t_us);
}

void LiftSession::on_cycle_end(int64_t t_us) { loop_->on_cycle_end(t_us); }

void LiftSession::on_prediction(const com_prediction_t& prediction, double cycle_start_s, int64_t t_us) {
  if (!predictions_dropped_) loop_->on_prediction(prediction, cycle_start_s, t_us);
}

void LiftSession::apply_due_faults(double t_s) {
  while (next_fault_ < options_.faults.size() && options_.faults[next_fault_].t_s <= t_s) {
    const std::string& name = options_.faults[next_fault_++].name;
    if (name == "imu_dropout") imus_dropped_ = true;
    else if (name == "prediction_missing") predictions_dropped_ = true;
    else if (name == "script_error") loop_->set_script_health(true, static_cast<int64_t>(t_s * 1e6));
    else if (name == "operator_pause") loop_->operator_pause();
    else if (name == "operator_stop") loop_->operator_stop();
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
  now_us_ = t_us;
  const double t_s = static_cast<double>(t_us) * 1e-6;
  apply_due_faults(t_s);
  loop_->set_bus_off(plant_->bus_off());
  loop_->tick(t_us);
  plant_->advance(period_s_);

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
  ending_ = true;
  LiftDemand d = loop_->requested();
  d.treadmill_mps = 0.0;
  loop_->request(d);
}

nlohmann::json LiftSession::summary() const {
  const TrackingStats& s = loop_->stats();
  const double bw_n = subject_.mass_kg * kGravity;
  auto finite_or_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j = {
      {"strategy", strategy_name(options_.strategy)},
      {"support_ratio", options_.support_ratio},
      {"beta", options_.strategy == Strategy::Blend ? options_.beta : options_.strategy == Strategy::Vcha ? 1.0 : 0.0},
      {"device", options_.device.name},
      {"control_rate_hz", options_.device.control.rate_hz},
      {"plans", plans_},
      {"pretension_plan_ms", plan_ms_},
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
