#include "session/protocol/script_session.hpp"

#include "bws/protocol_event_t.hpp"
#include "core/error.hpp"
#include "core/rotation.hpp"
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

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

lua::Granted grant(double requested, double lo, double hi, const std::string& lo_why, const std::string& hi_why) {
  lua::Granted g;
  g.requested = requested;
  g.granted = std::clamp(requested, lo, hi);
  g.clipped = g.granted != requested;
  if (requested < lo) g.limit = lo_why;
  if (requested > hi) g.limit = hi_why;
  return g;
}

const char* side_word(Side s) { return s == Side::Right ? "right" : "left"; }

}  // namespace

ScriptSession::ScriptSession(ScriptSessionOptions options) : options_(std::move(options)) {}
ScriptSession::~ScriptSession() = default;

// ---------------------------------------------------------------- driver

void ScriptSession::start(SessionControl& s) {
  session_ = &s;
  lua::SandboxOptions sb = options_.sandbox;
  sb.seed = s.seed();
  sb.print = [this](const std::string& line) { log(line); };
  lua::ScriptHost& host = *this;
  runner_ = std::make_unique<lua::ProtocolRunner>(host, sb);
  steps_every_ = std::max(1, static_cast<int>(std::lround(100.0 / kStepHz)));
  if (LiftSession* l = s.lift()) {
    l->watch_script();
    l->script_heartbeat(s.now_us(), true);
    belt_cmd_mps_ = belt_target_mps_ = l->requested_belt_speed();
  }
  // Loaded now, so that a script that does not even load stops the session
  // before the subject walks; its main chunk starts after the standing
  // calibration (begin()).
  runner_->start(options_.protocol_path);
  check_health();
}

bool ScriptSession::ready_to_begin(SessionControl& s) const {
  // Homing, pretension and the 3 s standing calibration come first: the
  // protocol's phases start when the subject starts walking.
  if (LiftSession* l = s.lift()) return l->walking();
  return s.angles() != nullptr;
}

void ScriptSession::on_sample(SessionControl& s) {
  session_ = &s;
  const double dt = s.now_s() - last_sample_s_;
  last_sample_s_ = s.now_s();
  if (belt_set_) {
    // The script's ramp; the envelope's own acceleration limit acts after it.
    const double step = belt_ramp_mps2_ > 0.0 ? belt_ramp_mps2_ * std::max(dt, 0.0) : 1e9;
    belt_cmd_mps_ += std::clamp(belt_target_mps_ - belt_cmd_mps_, -step, step);
    if (LiftSession* l = s.lift()) l->set_belt_speed(belt_cmd_mps_);
  }
  if (!begun_ && ready_to_begin(s)) {
    begun_ = true;
    samples_ = 0;
    calibrated_at_s_ = s.now_s();
  }
  // The paper resets the IMU calibration after 30 minutes of use: prompt the
  // operator (BWS_PROTOCOL) every recalibration_s of walking since it.
  const double every = options_.recalibration_s;
  if (begun_ && s.now_s() - calibrated_at_s_ >= every * (recalibration_prompts_ + 1)) {
    ++recalibration_prompts_;
    s.protocol_event(protocol_event_t::KIND_LOG, "",
                     "recalibration due: the IMU calibration is " + number_text(every * recalibration_prompts_ / 60.0) +
                         " min old (the paper recalibrates every 30 min); stand the subject still for 3 s at the "
                         "next rest");
  }
  if (begun_ && runner_->status() == lua::ProtocolRunner::Status::Running && samples_ % steps_every_ == 0) {
    runner_->step(s.now_s());
    check_health();
  }
  ++samples_;
  // The host's heartbeat (the supervisor's script watchdog), every sample.
  if (LiftSession* l = s.lift()) l->script_heartbeat(s.now_us(), runner_->healthy());
}

void ScriptSession::on_cycle(SessionControl& s, const kinematics::GaitCycle& c, bool paretic) {
  session_ = &s;
  ++cycles_total_;
  if (!phases_.empty()) ++phases_.back().cycles;
  stance_pct_[index(c.side)] = c.stance_pct;
  lua::CycleEvent e;
  e.index = c.index;
  e.side = side_word(c.side);
  e.paretic = paretic;
  e.start_s = c.t_start_s;
  e.end_s = c.t_end_s;
  e.duration_s = c.duration_s;
  e.stance_pct = c.stance_pct;
  e.swing_pct = 100.0 - c.stance_pct;
  e.hip_rom_deg = deg(c.hip_rom_rad);
  e.knee_rom_deg = deg(c.knee_rom_rad);
  e.speed_mps = treadmill_speed();
  const double a = stance_pct_[0], b = stance_pct_[1];
  e.stance_symmetry_pct = (a >= 0.0 && b >= 0.0) ? 100.0 * std::abs(a - b) / (0.5 * (a + b)) : std::nan("");
  runner_->deliver_cycle(e);
  check_health();
}

void ScriptSession::on_safety(SessionControl& s, const safety_state_t& t) {
  session_ = &s;
  runner_->deliver_safety(supervisor::safe_state_name(static_cast<supervisor::SafeState>(t.state)), t.text);
  check_health();
}

bool ScriptSession::finished() const { return runner_ && runner_->status() != lua::ProtocolRunner::Status::Running; }

void ScriptSession::end(SessionControl& s, const std::string& outcome) {
  session_ = &s;
  close_phase();
  s.protocol_event(protocol_event_t::KIND_LOG, "", "protocol " + std::string(lua::to_string(runner_->status())) +
                                                        ", session " + outcome);
}

const std::string& ScriptSession::error() const {
  static const std::string none;
  return runner_ ? runner_->error() : none;
}

bool ScriptSession::script_finished() const {
  return runner_ && runner_->status() == lua::ProtocolRunner::Status::Finished;
}

nlohmann::json ScriptSession::report() const {
  nlohmann::json phases = nlohmann::json::array();
  for (const PhaseRecord& p : phases_)
    phases.push_back({{"name", p.name}, {"start_s", p.start_s}, {"duration_s", p.duration_s}, {"cycles", p.cycles}});
  nlohmann::json clipped = nlohmann::json::array();
  for (const RequestClip& c : clips_)
    clipped.push_back({{"t_s", c.t_s}, {"command", c.command}, {"requested", c.requested}, {"granted", c.granted},
                       {"limit", c.limit}});
  return {{"phases", phases}, {"clipped", clipped}, {"finished", script_finished()},
          {"error", error().empty() ? nlohmann::json(nullptr) : nlohmann::json(error())}};
}

void ScriptSession::check_health() {
  if (error_reported_ || runner_->healthy()) return;
  error_reported_ = true;
  session_->protocol_event(protocol_event_t::KIND_SCRIPT_ERROR, "", runner_->error());
  // The supervisor holds the lift (CAUSE_SCRIPT_ERROR) from the next tick.
  if (LiftSession* l = session_->lift()) l->report_script_error(session_->now_us());
}

void ScriptSession::close_phase() {
  if (phases_.empty() || phases_.back().duration_s > 0.0) return;
  phases_.back().duration_s = session_->now_s() - phases_.back().start_s;
}

double ScriptSession::body_weight_n() const { return options_.subject.mass_kg * kGravity; }

// ------------------------------------------------------------- script host

double ScriptSession::now_s() const { return session_->now_s(); }

lua::SessionInfo ScriptSession::session() const {
  lua::SessionInfo i;
  i.session_dir = session_->session_dir();
  i.protocol = options_.protocol_path;
  i.seed = session_->seed();
  i.simulated = true;
  i.clinic = options_.clinic;
  return i;
}

std::vector<lua::ImuStatus> ScriptSession::imus() const {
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

lua::JointAngles ScriptSession::joint_angles() const {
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

int ScriptSession::cycles_completed(const std::string& side) const {
  if (side == "right") return session_->cycles(Side::Right);
  if (side == "left") return session_->cycles(Side::Left);
  return session_->cycles(Side::Right) + session_->cycles(Side::Left);
}

std::string ScriptSession::model_name() const { return session_->model_id(); }

lua::PredictionInfo ScriptSession::prediction() const {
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

void ScriptSession::swap_model(const std::string& path) { session_->swap_model(path); }

lua::LiftStatus ScriptSession::lift() const {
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

lua::Granted ScriptSession::set_lift_mode(const std::string& mode) {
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
  return g;
}

lua::Granted ScriptSession::set_support_ratio(double r) {
  LiftSession* l = session_->lift();
  if (!l) return grant(r, 0.0, 0.0, "this session has no lift", "this session has no lift");
  // Constant BWS must stay inside the harness force band of the device.
  const auto& h = l->device().harness;
  const double lo = h.force_min_n / body_weight_n(), hi = std::min(1.0, h.force_max_n / body_weight_n());
  const lua::Granted g = grant(r, lo, hi, "harness force_min_n " + number_text(h.force_min_n) + " N",
                               "harness force_max_n " + number_text(h.force_max_n) + " N");
  l->set_support_ratio(g.granted);
  return g;
}

lua::Granted ScriptSession::set_beta(double beta) {
  LiftSession* l = session_->lift();
  const lua::Granted g = grant(beta, 0.0, 1.0, "beta min 0", "beta max 1");
  if (l) l->set_beta(g.granted);
  return g;
}

lua::Granted ScriptSession::set_height_offset(double m) {
  LiftSession* l = session_->lift();
  const lua::Granted g = grant(m, -kHeightOffsetMaxM, kHeightOffsetMaxM, "height offset min -0.2 m",
                               "height offset max 0.2 m");
  if (l) l->set_height_offset(g.granted);
  return g;
}

double ScriptSession::treadmill_speed() const {
  LiftSession* l = session_->lift();
  return l ? l->loop().treadmill_feedback().speed_mps : 0.0;
}

lua::Granted ScriptSession::set_treadmill_speed(double mps, double ramp_mps2) {
  LiftSession* l = session_->lift();
  if (!l) return grant(mps, 0.0, 0.0, "this session has no treadmill", "this session has no treadmill");
  const auto& t = l->device().treadmill;
  lua::Granted g = grant(mps, 0.0, t.speed_max_mps, "treadmill speed min 0 m/s",
                         "treadmill speed_max_mps " + number_text(t.speed_max_mps) + " m/s");
  belt_target_mps_ = g.granted;
  belt_ramp_mps2_ = std::clamp(ramp_mps2, 0.0, t.accel_max_mps2);
  if (ramp_mps2 > t.accel_max_mps2) {
    // The ramp is a request too: faster than the belt may accelerate is clipped.
    lua::Granted r = grant(ramp_mps2, 0.0, t.accel_max_mps2, "",
                           "treadmill accel_max_mps2 " + number_text(t.accel_max_mps2) + " m/s^2");
    report_clip("bws.treadmill.set_speed ramp", r);
  }
  if (!belt_set_) belt_cmd_mps_ = treadmill_speed();
  belt_set_ = true;
  return g;
}

void ScriptSession::phase(const std::string& name) {
  close_phase();
  PhaseRecord p;
  p.name = name;
  p.start_s = session_->now_s();
  phases_.push_back(p);
  session_->protocol_event(protocol_event_t::KIND_PHASE_START, name, name);
}

void ScriptSession::mark(const std::string& label) {
  session_->protocol_event(protocol_event_t::KIND_MARK, "", label);
}

void ScriptSession::annotate(const std::string& text) {
  session_->protocol_event(protocol_event_t::KIND_LOG, "", "note: " + text);
}

void ScriptSession::capture_start(const std::string& segment) { session_->capture_start(segment); }
void ScriptSession::capture_stop() { session_->capture_stop(); }

void ScriptSession::log(const std::string& text) { session_->protocol_event(protocol_event_t::KIND_LOG, "", text); }

void ScriptSession::report_clip(const std::string& command, const lua::Granted& g) {
  RequestClip c;
  c.t_s = session_->now_s();
  c.command = command;
  c.requested = g.requested;
  c.granted = g.granted;
  c.limit = g.limit;
  clips_.push_back(c);
  // A refusal (a mode the session cannot give) carries no numbers.
  if (g.requested == g.granted)
    session_->report_clip("protocol request refused: " + command + " (" + g.limit + ")");
  else
    session_->report_clip("protocol request clipped: " + command + " " + number_text(g.requested) + " -> " +
                          number_text(g.granted) + " (" + g.limit + ")");
}

}  // namespace bws::session
