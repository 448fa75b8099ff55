#include "session/protocol/session_host.hpp"
#include "core/text.hpp"

#include "bws/protocol_event_t.hpp"
#include "core/error.hpp"
#include "core/rotation.hpp"
#include "motion/bws_controller.hpp"
#include "session/supervisor/faults.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bws::session {
namespace {

constexpr double kGravity = 9.81;
// The VCHA trajectory offset a script may ask for: the harness geometry's
// adjustment range in `bws simulate --height-offset` (±0.2 m).
constexpr double kHeightOffsetMaxM = 0.2;

lua::Granted grant(double requested, double lo, double hi, const std::string& lo_why, const std::string& hi_why) {
  lua::Granted g;
  g.requested = requested;
  g.granted = std::clamp(requested, lo, hi);
  g.clipped = g.granted != requested;
  if (requested < lo) g.limit = lo_why;
  if (requested > hi) g.limit = hi_why;
  return g;
}

}  // namespace


const std::vector<GainBound>& live_gain_bounds() {
  // Around the defaults (55 rad/s, 0.8, 20 /s, 0.5 /s, 0.2 /s, 1; motion/bws_controller.hpp):
  // wide enough to tune a harness, narrow enough that no value makes the
  // admittance loop ring (zeta >= 0.5) or lets r and beta jump.
  static const std::vector<GainBound> bounds = {
      {"admittance_bandwidth", 20.0, 80.0, "rad/s"}, {"admittance_damping", 0.5, 1.5, ""},
      {"tracking_gain", 5.0, 40.0, "1/s"},           {"beta_rate", 0.05, 1.0, "1/s"},
      {"ratio_rate", 0.05, 0.5, "1/s"},             {"prediction_feedforward", 0.0, 1.0, ""},
  };
  return bounds;
}

SessionHost::SessionHost(SessionHostOptions options) : options_(std::move(options)) {}

void SessionHost::attach(SessionControl& s) {
  session_ = &s;
  if (belt_->initialised) return;
  belt_->initialised = true;
  if (LiftSession* l = s.lift()) belt_->cmd_mps = belt_->target_mps = l->requested_belt_speed();
}

void SessionHost::step_belt() {
  BeltRamp& b = *belt_;
  const double dt = session_->now_s() - b.last_step_s;
  b.last_step_s = session_->now_s();
  if (!b.set) return;
  // The script's ramp; the envelope's own acceleration limit acts after it.
  const double step = b.ramp_mps2 > 0.0 ? b.ramp_mps2 * std::max(dt, 0.0) : 1e9;
  b.cmd_mps += std::clamp(b.target_mps - b.cmd_mps, -step, step);
  if (LiftSession* l = session_->lift()) l->set_belt_speed(b.cmd_mps);
}

void SessionHost::close_phase() {
  if (phases_.empty() || phases_.back().duration_s > 0.0) return;
  phases_.back().duration_s = session_->now_s() - phases_.back().start_s;
}

double SessionHost::body_weight_n() const { return options_.subject.mass_kg * kGravity; }

double SessionHost::now_s() const { return session_->now_s(); }

lua::SessionInfo SessionHost::session() const {
  lua::SessionInfo i;
  i.session_dir = session_->session_dir();
  i.protocol = options_.protocol;
  i.seed = session_->seed();
  i.simulated = true;
  i.clinic = options_.clinic;
  return i;
}

std::vector<lua::ImuStatus> SessionHost::imus() const {
  std::vector<lua::ImuStatus> out;
  for (int k = 0; k < kNumSegments; ++k) {
    const auto seg = static_cast<Segment>(k);
    const ImuHealth h = session_->imu(seg);
    lua::ImuStatus st;
    st.segment = segment_name(seg);
    st.healthy = h.healthy;
    st.rate_hz = h.rate_hz;
    st.age_s = h.age_s;
    st.quaternion_xyzw = h.q_xyzw;
    out.push_back(st);
  }
  return out;
}

lua::JointAngles SessionHost::joint_angles() const {
  lua::JointAngles j;
  const kinematics::AngleSample* a = session_->angles();
  if (!a) return j;
  const int R = index(Side::Right), L = index(Side::Left);
  j.hip_flexion_r = deg(a->angles.hip[R].flexion);
  j.hip_flexion_l = deg(a->angles.hip[L].flexion);
  j.knee_flexion_r = deg(a->angles.knee[R].flexion);
  j.knee_flexion_l = deg(a->angles.knee[L].flexion);
  j.hip_abduction_r = -deg(a->angles.hip[R].adduction);
  j.hip_abduction_l = -deg(a->angles.hip[L].adduction);
  j.hip_rotation_r = deg(a->angles.hip[R].rotation);
  j.hip_rotation_l = deg(a->angles.hip[L].rotation);
  j.valid = a->hip_valid[R] && a->hip_valid[L] && a->knee_valid[R] && a->knee_valid[L];
  return j;
}

int SessionHost::cycles_completed(const std::string& side) const {
  if (side == "right") return session_->cycles(Side::Right);
  if (side == "left") return session_->cycles(Side::Left);
  return session_->cycles(Side::Right) + session_->cycles(Side::Left);
}

std::string SessionHost::model_name() const { return session_->model_id(); }

lua::PredictionInfo SessionHost::prediction() const {
  lua::PredictionInfo p;
  const com_prediction_t* m = session_->last_prediction();
  if (!m) return p;
  p.valid = true;
  p.cycle_index = m->cycle_index;
  p.duration_s = m->duration_s;
  p.com_height_m.resize(100);
  for (int i = 0; i < 100; ++i) p.com_height_m[static_cast<size_t>(i)] = m->height_norm[i] * m->body_height_m;
  p.latency_ms = 0.0;  // batch sessions wait for each prediction; real-time latency is in the manifest
  return p;
}

void SessionHost::swap_model(const std::string& path) { session_->swap_model(path); }

std::unique_ptr<lua::PreparedModel> prepare_model_file(const std::string& path) {
  auto prepared = std::make_unique<PreparedStagedModel>();
  prepared->staged = stage_model(path);
  return prepared;
}

void SessionHost::swap_prepared_model(const std::string& path, std::unique_ptr<lua::PreparedModel> prepared) {
  auto* staged = dynamic_cast<PreparedStagedModel*>(prepared.get());
  if (staged == nullptr) return swap_model(path);
  session_->swap_model(std::move(staged->staged));
}

lua::LiftStatus SessionHost::lift() const {
  lua::LiftStatus st;
  LiftSession* l = session_->lift();
  if (!l) {
    st.mode = "none";
    st.safety_state = "normal";
    return st;
  }
  const supervisor::SafeState s = l->safety_state();
  st.mode = s >= supervisor::SafeState::Hold ? safe_state_name(s) : strategy_name(l->strategy());
  st.support_ratio = l->support_ratio();
  st.beta = l->strategy() == Strategy::Vcha ? 1.0 : l->strategy() == Strategy::Blend ? l->beta() : 0.0;
  st.height_offset_m = l->height_offset();
  st.position_m = l->loop().lift_feedback().position_m;
  st.force_n = l->loop().force().force_n;
  st.safety_state = safe_state_name(s);
  const supervisor::StateSnapshot snap = l->loop().supervisor().snapshot();
  st.safety_cause = snap.has_reason ? supervisor::fault_name(snap.reason) : "";
  return st;
}

lua::Granted SessionHost::set_lift_mode(const std::string& mode) {
  lua::Granted g;
  LiftSession* l = session_->lift();
  if (!l) {
    g.clipped = true;
    g.limit = "this session has no lift";
    return g;
  }
  const Strategy want = parse_strategy(mode);  // the bindings pass only known names
  if (want != Strategy::ConstantBws && session_->model_id().empty()) {
    g.clipped = true;
    g.limit = std::string(mode) + " follows the CoM prediction and this session has no model";
    return g;
  }
  l->set_strategy(want);
  observed("mode");
  return g;
}

lua::Granted SessionHost::set_support_ratio(double r) {
  LiftSession* l = session_->lift();
  if (!l) return grant(r, 0.0, 0.0, "this session has no lift", "this session has no lift");
  // Constant BWS must stay inside the harness force band of the device.
  const auto& h = l->device().harness;
  const double lo = h.force_min_n / body_weight_n(), hi = std::min(1.0, h.force_max_n / body_weight_n());
  const lua::Granted g = grant(r, lo, hi, "harness force_min_n " + formatted("%.4g", h.force_min_n) + " N",
                               "harness force_max_n " + formatted("%.4g", h.force_max_n) + " N");
  l->set_support_ratio(g.granted);
  observed("support_ratio");
  return g;
}

lua::Granted SessionHost::set_beta(double beta) {
  LiftSession* l = session_->lift();
  const lua::Granted g = grant(beta, 0.0, 1.0, "beta min 0", "beta max 1");
  if (l) {
    l->set_beta(g.granted);
    observed("beta");
  }
  return g;
}

lua::Granted SessionHost::set_height_offset(double m) {
  LiftSession* l = session_->lift();
  const lua::Granted g = grant(m, -kHeightOffsetMaxM, kHeightOffsetMaxM, "height offset min -0.2 m",
                               "height offset max 0.2 m");
  if (l) {
    l->set_height_offset(g.granted);
    observed("height_offset");
  }
  return g;
}

lua::GainsInfo SessionHost::gains() const {
  lua::GainsInfo i;
  LiftSession* l = session_->lift();
  if (!l) return i;
  const motion::ControllerGains& g = l->loop().controller().gains();
  i.available = true;
  i.admittance_bandwidth_rad_s = std::sqrt(g.harness_stiffness_npm / g.admittance_mass_kg);
  i.admittance_damping_ratio = g.admittance_damping_nspm * i.admittance_bandwidth_rad_s / (2.0 * g.harness_stiffness_npm);
  i.tracking_gain_per_s = g.tracking_gain;
  i.beta_rate_per_s = g.beta_rate_per_s;
  i.ratio_rate_per_s = g.ratio_rate_per_s;
  i.prediction_feedforward = g.prediction_feedforward;
  return i;
}

lua::Granted SessionHost::set_gains(const lua::GainsInfo& req) {
  lua::Granted out;
  LiftSession* l = session_->lift();
  if (!l) {
    out.clipped = true;
    out.limit = "this session has no lift";
    return out;
  }
  const double asked[] = {req.admittance_bandwidth_rad_s, req.admittance_damping_ratio, req.tracking_gain_per_s,
                          req.beta_rate_per_s, req.ratio_rate_per_s, req.prediction_feedforward};
  const std::vector<GainBound>& bounds = live_gain_bounds();
  for (size_t k = 0; k < bounds.size(); ++k) {
    const double v = asked[k];
    if (std::isnan(v) || (v >= bounds[k].lo && v <= bounds[k].hi)) continue;
    // Refused as a whole: half a retune is a tuning nobody asked for.
    const std::string unit = bounds[k].unit[0] ? std::string(" ") + bounds[k].unit : "";
    out.clipped = true;
    out.requested = out.granted = v;
    out.limit = std::string(bounds[k].name) + " " + formatted("%.4g", v) + unit + " is outside the allowed [" +
                formatted("%.4g", bounds[k].lo) + ", " + formatted("%.4g", bounds[k].hi) + "]" + unit;
    return out;
  }
  const lua::GainsInfo now = gains();
  auto pick = [](double asked_v, double current) { return std::isnan(asked_v) ? current : asked_v; };
  const motion::ControllerGains& cur = l->loop().controller().gains();
  motion::ControllerGains g = motion::admittance_for(
      cur.harness_stiffness_npm, pick(req.admittance_bandwidth_rad_s, now.admittance_bandwidth_rad_s),
      pick(req.admittance_damping_ratio, now.admittance_damping_ratio), cur);
  g.tracking_gain = pick(req.tracking_gain_per_s, now.tracking_gain_per_s);
  g.beta_rate_per_s = pick(req.beta_rate_per_s, now.beta_rate_per_s);
  g.ratio_rate_per_s = pick(req.ratio_rate_per_s, now.ratio_rate_per_s);
  g.prediction_feedforward = pick(req.prediction_feedforward, now.prediction_feedforward);
  l->set_gains(g);
  observed("gains");
  return out;
}

double SessionHost::treadmill_speed() const {
  LiftSession* l = session_->lift();
  return l ? l->loop().treadmill_feedback().speed_mps : 0.0;
}

lua::Granted SessionHost::set_treadmill_speed(double mps, double ramp_mps2) {
  LiftSession* l = session_->lift();
  if (!l) return grant(mps, 0.0, 0.0, "this session has no treadmill", "this session has no treadmill");
  const auto& t = l->device().treadmill;
  lua::Granted g = grant(mps, 0.0, t.speed_max_mps, "treadmill speed min 0 m/s",
                         "treadmill speed_max_mps " + formatted("%.4g", t.speed_max_mps) + " m/s");
  BeltRamp& b = *belt_;
  b.target_mps = g.granted;
  b.ramp_mps2 = std::clamp(ramp_mps2, 0.0, t.accel_max_mps2);
  if (ramp_mps2 > t.accel_max_mps2) {
    // The ramp is a request too: faster than the belt may accelerate is clipped.
    lua::Granted r = grant(ramp_mps2, 0.0, t.accel_max_mps2, "",
                           "treadmill accel_max_mps2 " + formatted("%.4g", t.accel_max_mps2) + " m/s^2");
    report_clip("bws.treadmill.set_speed ramp", r);
  }
  if (!b.set) b.cmd_mps = treadmill_speed();
  b.set = true;
  observed("belt_speed");
  return g;
}

void SessionHost::phase(const std::string& name) {
  close_phase();
  PhaseRecord p;
  p.name = name;
  p.start_s = session_->now_s();
  phases_.push_back(p);
  session_->protocol_event(protocol_event_t::KIND_PHASE_START, name, name);
}

void SessionHost::mark(const std::string& label) {
  session_->protocol_event(protocol_event_t::KIND_MARK, "", label);
}

void SessionHost::annotate(const std::string& text) {
  session_->protocol_event(protocol_event_t::KIND_LOG, "", "note: " + text);
}

void SessionHost::capture_start(const std::string& segment) { session_->capture_start(segment); }
void SessionHost::capture_stop() { session_->capture_stop(); }

void SessionHost::log(const std::string& text) {
  if (log_sink_) log_sink_(text);
  else session_->protocol_event(protocol_event_t::KIND_LOG, "", text);
}

void SessionHost::report_clip(const std::string& command, const lua::Granted& g) {
  RequestClip c;
  c.t_s = session_->now_s();
  c.command = command;
  c.requested = g.requested;
  c.granted = g.granted;
  c.limit = g.limit;
  clips_.push_back(c);
  // A refusal (a mode the session cannot give) carries no numbers.
  if (g.requested == g.granted)
    session_->report_clip(options_.source + " request refused: " + command + " (" + g.limit + ")");
  else
    session_->report_clip(options_.source + " request clipped: " + command + " " + formatted("%.4g", g.requested) +
                          " -> " + formatted("%.4g", g.granted) + " (" + g.limit + ")");
}

}  // namespace bws::session
