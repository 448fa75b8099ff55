#include "session/monitor/monitor_state.hpp"

#include "bws/channels.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <limits>

namespace bws::monitor {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Drops receive times that left the rate window ending at `now`.
void prune(std::deque<double>& q, double now) {
  while (!q.empty() && q.front() <= now - kRateWindowS) q.pop_front();
}

// Messages in the window ending at `now`, per second. Counted, not pruned, so
// that rendering stays const; the deque is sorted because receive time only
// grows (one receiving thread, a monotonic clock).
double rate(const std::deque<double>& q, double now) {
  const auto first = std::upper_bound(q.begin(), q.end(), now - kRateWindowS);
  const auto last = std::upper_bound(q.begin(), q.end(), now);
  return static_cast<double>(std::distance(first, last)) / kRateWindowS;
}

std::vector<std::string> bit_names(int32_t bits, std::initializer_list<std::pair<int32_t, const char*>> names) {
  std::vector<std::string> out;
  int32_t known = 0;
  for (const auto& [bit, name] : names) {
    known |= bit;
    if (bits & bit) out.emplace_back(name);
  }
  if (bits & ~known) out.push_back("bits 0x" + [&] {
    char b[16];
    std::snprintf(b, sizeof b, "%x", static_cast<unsigned>(bits & ~known));
    return std::string(b);
  }());
  return out;
}

std::string join(const std::vector<std::string>& v, const char* sep, const char* empty) {
  if (v.empty()) return empty;
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

std::string clock_text(double s) {
  if (!std::isfinite(s)) return "-";
  const bool neg = s < 0;
  s = std::fabs(s);
  const auto minutes = static_cast<long>(s / 60);
  char b[48];
  std::snprintf(b, sizeof b, "%s%02ld:%04.1f", neg ? "-" : "", minutes, s - 60.0 * static_cast<double>(minutes));
  return b;
}

double secs(int64_t utime) { return static_cast<double>(utime) * 1e-6; }

// Table for names indexed by a small enum value; "<what> N" when out of range.
template <size_t N>
std::string pick(const char* const (&names)[N], int v, const char* what) {
  if (v >= 0 && v < static_cast<int>(N)) return names[v];
  return std::string(what) + " " + std::to_string(v);
}

template <class Msg>
bool decode_into(MonitorState& s, const void* data, size_t size, double recv_s) {
  Msg m;
  if (size > static_cast<size_t>(std::numeric_limits<int>::max())) return false;
  const int n = static_cast<int>(size);
  if (m.decode(data, 0, n) != n) return false;
  s.feed(m, recv_s);
  return true;
}

}  // namespace

double silent_after_s(const std::string& channel) {
  // Streams published at a fixed rate: 100 Hz or more (IMU, joints, lift,
  // force, belt, feet, truth) get half a second -- 50 missed periods, far past
  // jitter from a loaded host. The supervisor's report is 10 Hz
  // (LiftLoopConfig::safety_report_hz), the loop's 1 Hz.
  static const std::map<std::string, double> kTimeouts = {
      {channels::BWS_IMU, 0.5},        {channels::BWS_JOINTS, 0.5},     {channels::BWS_FOOT, 0.5},
      {channels::BWS_FORCE, 0.5},      {channels::BWS_LIFT_CMD, 0.5},   {channels::BWS_LIFT_STATE, 0.5},
      {channels::BWS_TREADMILL, 0.5},  {channels::BWS_TRUTH, 0.5},      {channels::BWS_SAFETY, 1.0},
      {channels::BWS_LOOP, 3.0},
  };
  const auto it = kTimeouts.find(channel);
  return it == kTimeouts.end() ? kInf : it->second;
}

std::string num(double x, const char* fmt) {
  if (!std::isfinite(x)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, fmt, x);
  return b;
}

std::string safety_state_name(int state) {
  static const char* const k[] = {"normal", "degrade", "hold", "stop"};
  return pick(k, state, "state");
}

std::string safety_cause_name(int cause) {
  static const char* const k[] = {"none",         "imu_stale",    "heartbeat_lost", "drive_fault", "loadcell_range",
                                  "script_error", "console_lost", "envelope",       "operator",    "emcy",
                                  "prediction",   "bus_off",      "loadcell_stuck", "capture"};
  return pick(k, cause, "cause");
}

std::string lift_mode_name(int mode) {
  // The engine's own names (motion/bws_controller.cpp lift_mode_name).
  static const char* const k[] = {"idle", "constant_force", "vcha", "blend", "planned", "hold", "quick_stop"};
  return pick(k, mode, "mode");
}

std::string drive_state_name(int state) {
  static const char* const k[] = {"not_ready",         "switch_on_disabled",    "ready_to_switch_on", "switched_on",
                                  "operation_enabled", "quick_stop_active",     "fault_reaction_active", "fault"};
  return pick(k, state, "drive state");
}

std::string sensor_name(int sensor_id) {
  static const char* const k[] = {"pelvis", "thigh_r", "shank_r", "thigh_l", "shank_l"};
  return pick(k, sensor_id, "sensor");
}

std::string protocol_kind_name(int kind) {
  static const char* const k[] = {"phase_start", "phase_end", "mark", "check_pass",
                                  "check_fail",  "log",       "script_error", "session_end"};
  return pick(k, kind, "kind");
}

std::vector<std::string> imu_status_names(int32_t status) {
  using I = imu_sample_t;
  return bit_names(status, {{I::STATUS_DROPPED, "dropped"}, {I::STATUS_DUPLICATE, "duplicate"},
                            {I::STATUS_NON_UNIT, "non_unit"}, {I::STATUS_NAN, "nan"}, {I::STATUS_STALE, "stale"}});
}

std::vector<std::string> force_status_names(int32_t status) {
  using F = harness_force_t;
  return bit_names(status, {{F::STATUS_OVER_RANGE, "over_range"}, {F::STATUS_UNDER_RANGE, "under_range"},
                            {F::STATUS_STALE, "stale"}, {F::STATUS_NAN, "nan"}});
}

std::vector<std::string> limit_names(int32_t limited) {
  using L = lift_command_t;
  return bit_names(limited, {{L::LIMIT_POSITION, "position"}, {L::LIMIT_SPEED, "speed"}, {L::LIMIT_ACCEL, "accel"},
                             {L::LIMIT_JERK, "jerk"}, {L::LIMIT_FORCE, "force"}});
}

// ---------------------------------------------------------------- feeding

MonitorState::Channel& MonitorState::note(const std::string& channel, double recv_s) {
  Channel& c = channels_[channel];
  ++c.count;
  c.last_recv_s = recv_s;
  c.recent.push_back(recv_s);
  prune(c.recent, recv_s);
  ++messages_;
  last_recv_s_ = std::max(last_recv_s_, recv_s);
  return c;
}

void MonitorState::clock(int64_t utime) {
  if (!session_utime_ || utime > *session_utime_) session_utime_ = utime;
}

bool MonitorState::feed(const std::string& channel, const void* data, size_t size, double recv_s) {
  // Every udpm receiver, this monitor included, sends itself one datagram on
  // LCM_SELF_TEST when it starts listening (LCM's routing check). It is not
  // session traffic: counting it would make an empty bus look alive.
  if (channel == kLcmSelfTest) return false;
  using DecodeFn = bool (*)(MonitorState&, const void*, size_t, double);
  static const std::map<std::string, DecodeFn> kDecoders = {
      {channels::BWS_SAFETY, &decode_into<safety_state_t>},
      {channels::BWS_LIFT_STATE, &decode_into<lift_state_t>},
      {channels::BWS_LIFT_CMD, &decode_into<lift_command_t>},
      {channels::BWS_FORCE, &decode_into<harness_force_t>},
      {channels::BWS_TREADMILL, &decode_into<treadmill_t>},
      {channels::BWS_PROTOCOL, &decode_into<protocol_event_t>},
      {channels::BWS_IMU, &decode_into<imu_sample_t>},
      {channels::BWS_GAIT_CYCLE, &decode_into<gait_cycle_t>},
      {channels::BWS_COM_PREDICTION, &decode_into<com_prediction_t>},
      {channels::BWS_LOOP, &decode_into<loop_stats_t>},
      {channels::BWS_GAINS, &decode_into<controller_gains_t>},
  };
  const auto it = kDecoders.find(channel);
  if (it != kDecoders.end()) {
    if (it->second(*this, data, size, recv_s)) return true;
    Channel& c = note(channel, recv_s);
    ++c.bad;
    const auto type = std::find_if(channels::kAll.begin(), channels::kAll.end(),
                                   [&](const channels::ChannelInfo& i) { return i.channel == channel; });
    last_bad_ = channel + ": a " + std::to_string(size) + "-byte message did not decode as " +
                std::string(type->type_name);
    return false;
  }
  note(channel, recv_s);  // shown with its rate; the monitor does not display its content
  return false;
}

void MonitorState::feed(const safety_state_t& m, double recv_s) {
  note(channels::BWS_SAFETY, recv_s);
  clock(m.utime);
  if (m.state != m.previous_state) {
    transition_ = Transition{m.utime, m.previous_state, m.state, m.cause, m.text};
    ++transitions_;
  } else if (m.cause != safety_state_t::CAUSE_NONE &&
             (m.cause == safety_state_t::CAUSE_ENVELOPE || !safety_ || m.cause != safety_->cause)) {
    // A same-state message with a new cause is news (a refused resume), and so
    // is every envelope report (each names what is being limited); the
    // periodic report repeating the current state's cause is not.
    note_ = m;
  }
  safety_ = m;
}

void MonitorState::feed(const lift_state_t& m, double recv_s) {
  note(channels::BWS_LIFT_STATE, recv_s);
  clock(m.utime);
  lift_ = m;
}

void MonitorState::feed(const lift_command_t& m, double recv_s) {
  note(channels::BWS_LIFT_CMD, recv_s);
  clock(m.utime);
  lift_cmd_ = m;
}

void MonitorState::feed(const harness_force_t& m, double recv_s) {
  note(channels::BWS_FORCE, recv_s);
  clock(m.utime);
  force_ = m;
}

void MonitorState::feed(const treadmill_t& m, double recv_s) {
  note(channels::BWS_TREADMILL, recv_s);
  clock(m.utime);
  treadmill_ = m;
}

void MonitorState::feed(const protocol_event_t& m, double recv_s) {
  note(channels::BWS_PROTOCOL, recv_s);
  clock(m.utime);
  protocol_ = m;
}

void MonitorState::feed(const imu_sample_t& m, double recv_s) {
  Channel& c = note(channels::BWS_IMU, recv_s);
  clock(m.utime);
  if (m.sensor_id < 0 || m.sensor_id >= kSensors) {
    ++c.bad;  // a sensor id outside SENSOR_*: counted, never indexed
    last_bad_ = "BWS_IMU: sensor_id " + std::to_string(m.sensor_id) + " is not one of the five sensors";
    return;
  }
  Sensor& s = sensors_[m.sensor_id];
  ++s.count;
  s.last_recv_s = recv_s;
  s.last_status = m.status;
  s.recent.push_back(recv_s);
  prune(s.recent, recv_s);
  if (m.status == 0) {  // "0 = sample good" (imu_sample_t.lcm)
    s.last_valid_recv_s = recv_s;
    s.recent_valid.push_back(recv_s);
  }
  prune(s.recent_valid, recv_s);
}

void MonitorState::feed(const gait_cycle_t& m, double recv_s) {
  note(channels::BWS_GAIT_CYCLE, recv_s);
  clock(m.utime);
  if (m.side != gait_cycle_t::SIDE_RIGHT && m.side != gait_cycle_t::SIDE_LEFT) {
    ++channels_[channels::BWS_GAIT_CYCLE].bad;
    last_bad_ = "BWS_GAIT_CYCLE: side " + std::to_string(m.side) + " is neither right (0) nor left (1)";
    return;
  }
  cycle_[m.side] = m;
  if (prediction_ && prediction_->side == m.side && prediction_->cycle_index == m.index)
    prediction_actual_s_ = m.duration_s;
}

void MonitorState::feed(const com_prediction_t& m, double recv_s) {
  note(channels::BWS_COM_PREDICTION, recv_s);
  clock(m.utime);
  prediction_ = m;
  prediction_actual_s_.reset();
}

void MonitorState::feed(const loop_stats_t& m, double recv_s) {
  note(channels::BWS_LOOP, recv_s);
  clock(m.utime);
  loop_ = m;
}

void MonitorState::feed(const controller_gains_t& m, double recv_s) {
  note(channels::BWS_GAINS, recv_s);
  clock(m.utime);
  gains_ = m;
}

// ---------------------------------------------------------------- reading

std::vector<std::string> MonitorState::silent_channels(double now_s) const {
  std::vector<std::string> out;
  for (const auto& [name, c] : channels_)
    if (now_s - c.last_recv_s > silent_after_s(name)) out.push_back(name);
  return out;
}

std::string MonitorState::imu_health(int sensor, double now_s) const {
  const Sensor& s = sensors_[sensor];
  if (s.count == 0) return "none";
  if (now_s - s.last_recv_s > kImuSilentAfterS) return "silent";
  if (s.last_valid_recv_s < 0 || now_s - s.last_valid_recv_s > kImuStaleAfterS) return "stale";
  if (rate(s.recent_valid, now_s) < rate(s.recent, now_s)) return "degraded";  // invalid samples in the window
  return "ok";
}

nlohmann::json MonitorState::imu_json(int sensor, double now_s) const {
  const Sensor& s = sensors_[sensor];
  nlohmann::json j;
  j["sensor"] = sensor_name(sensor);
  j["count"] = s.count;
  j["rate_hz"] = rate(s.recent, now_s);
  j["valid_rate_hz"] = rate(s.recent_valid, now_s);
  j["last_valid_age_s"] = s.last_valid_recv_s < 0 ? nlohmann::json() : nlohmann::json(now_s - s.last_valid_recv_s);
  j["status"] = imu_status_names(s.last_status);
  j["health"] = imu_health(sensor, now_s);
  return j;
}

nlohmann::json MonitorState::to_json(double now_s) const {
  using nlohmann::json;
  json j;
  j["receive_time_s"] = now_s;
  j["messages"] = messages_;
  j["session_clock_s"] = session_utime_ ? json(secs(*session_utime_)) : json();
  j["last_message_age_s"] = messages_ ? json(now_s - last_recv_s_) : json();

  json safety;
  if (safety_) {
    const auto& m = *safety_;
    safety["state"] = safety_state_name(m.state);
    safety["cause"] = safety_cause_name(m.cause);
    safety["text"] = m.text;
    safety["t_s"] = secs(m.utime);
    safety["limits"] = {{"position_min_m", m.position_min_m},   {"position_max_m", m.position_max_m},
                        {"speed_max_mps", m.speed_max_mps},     {"accel_max_mps2", m.accel_max_mps2},
                        {"jerk_max_mps3", m.jerk_max_mps3},     {"force_min_n", m.force_min_n},
                        {"force_max_n", m.force_max_n},         {"treadmill_speed_max_mps", m.treadmill_speed_max_mps},
                        {"treadmill_accel_max_mps2", m.treadmill_accel_max_mps2}};
    safety["transitions"] = transitions_;
    safety["last_transition"] =
        transition_ ? json{{"t_s", secs(transition_->utime)},
                           {"from", safety_state_name(transition_->from)},
                           {"to", safety_state_name(transition_->to)},
                           {"cause", safety_cause_name(transition_->cause)},
                           {"text", transition_->text}}
                    : json();
    safety["last_note"] = note_ ? json{{"t_s", secs(note_->utime)},
                                       {"cause", safety_cause_name(note_->cause)},
                                       {"text", note_->text}}
                                : json();
  }
  j["safety"] = safety;

  json lift;
  if (lift_) {
    const auto& m = *lift_;
    lift = {{"mode", lift_mode_name(m.mode)},        {"position_m", m.position_m},
            {"velocity_mps", m.velocity_mps},        {"force_n", m.force_n},
            {"support_ratio", m.support_ratio},      {"beta", m.beta},
            {"following_error_m", m.following_error_m}, {"drive_state", drive_state_name(m.drive_state)},
            {"error_code", m.error_code},            {"homed", m.homed != 0}};
  }
  if (lift_cmd_) {
    const auto& m = *lift_cmd_;
    lift["command"] = {{"mode", lift_mode_name(m.mode)}, {"position_m", m.position_m},   {"velocity_mps", m.velocity_mps},
                       {"force_n", m.force_n},           {"support_ratio", m.support_ratio}, {"beta", m.beta},
                       {"limited", limit_names(m.limited)}};
  }
  j["lift"] = lift;

  json force;
  if (force_) {
    force = {{"force_n", force_->force_n}, {"status", force_status_names(force_->status)}};
    // In the supervisor's harness band? Unknown (null) until BWS_SAFETY told the band, or for a NaN force.
    force["in_band"] = safety_ && std::isfinite(force_->force_n)
                           ? json(force_->force_n >= safety_->force_min_n && force_->force_n <= safety_->force_max_n)
                           : json();
  }
  j["force"] = force;

  j["treadmill"] = treadmill_ ? json{{"commanded_mps", treadmill_->commanded_speed_mps},
                                     {"actual_mps", treadmill_->actual_speed_mps},
                                     {"running", treadmill_->running != 0},
                                     {"drive_state", drive_state_name(treadmill_->drive_state)}}
                              : json();
  j["protocol"] = protocol_ ? json{{"phase_index", protocol_->phase_index},
                                   {"phase", protocol_->phase},
                                   {"last", {{"t_s", secs(protocol_->utime)},
                                             {"kind", protocol_kind_name(protocol_->kind)},
                                             {"text", protocol_->text}}}}
                            : json();

  j["imu"] = json::array();
  for (int k = 0; k < kSensors; ++k) j["imu"].push_back(imu_json(k, now_s));

  json gait;
  for (int side = 0; side < 2; ++side) {
    const char* name = side == gait_cycle_t::SIDE_RIGHT ? "right" : "left";
    const auto& c = cycle_[side];
    gait[name] = c ? json{{"index", c->index},           {"t_s", secs(c->utime)},
                          {"duration_s", c->duration_s}, {"stance_pct", c->stance_pct},
                          {"hip_rom_deg", c->hip_rom_deg}, {"knee_rom_deg", c->knee_rom_deg},
                          {"speed_mps", c->speed_mps}}
                   : json();
  }
  j["gait"] = gait;
  j["prediction"] = prediction_ ? json{{"t_s", secs(prediction_->utime)},
                                       {"model_id", prediction_->model_id},
                                       {"side", prediction_->side == 0 ? "right" : "left"},
                                       {"cycle_index", prediction_->cycle_index},
                                       {"duration_s", prediction_->duration_s},
                                       {"actual_duration_s", prediction_actual_s_ ? json(*prediction_actual_s_) : json()}}
                                : json();
  j["loop"] = loop_ ? json{{"period_s", loop_->period_s},           {"ticks", loop_->ticks},
                           {"overruns", loop_->overruns},           {"lateness_p50_us", loop_->lateness_p50_us},
                           {"lateness_p99_us", loop_->lateness_p99_us}, {"lateness_max_us", loop_->lateness_max_us},
                           {"tick_max_us", loop_->tick_max_us},     {"ring_dropped", loop_->ring_dropped},
                           {"ring_high_water", loop_->ring_high_water}, {"ring_capacity", loop_->ring_capacity}}
                    : json();

  // The admittance as the console tunes it: w_n = sqrt(k / M), zeta = D w_n / (2 k).
  if (gains_) {
    const controller_gains_t& g = *gains_;
    const double wn = std::sqrt(g.harness_stiffness_npm / g.admittance_mass_kg);
    j["gains"] = {{"t_s", secs(g.utime)},
                  {"harness_stiffness_npm", g.harness_stiffness_npm},
                  {"admittance_bandwidth_rad_s", wn},
                  {"admittance_damping_ratio", g.admittance_damping_nspm * wn / (2.0 * g.harness_stiffness_npm)},
                  {"tracking_gain_per_s", g.tracking_gain_per_s},
                  {"beta_rate_per_s", g.beta_rate_per_s},
                  {"ratio_rate_per_s", g.ratio_rate_per_s},
                  {"prediction_feedforward", g.prediction_feedforward},
                  {"force_filter_hz", g.force_filter_hz}};
  } else {
    j["gains"] = json();
  }

  j["channels"] = json::array();
  for (const auto& [name, c] : channels_) {
    const double timeout = silent_after_s(name);
    j["channels"].push_back({{"channel", name},
                             {"count", c.count},
                             {"rate_hz", rate(c.recent, now_s)},
                             {"age_s", now_s - c.last_recv_s},
                             {"silent_after_s", std::isfinite(timeout) ? json(timeout) : json()},
                             {"silent", now_s - c.last_recv_s > timeout},
                             {"bad", c.bad}});
  }
  j["silent"] = silent_channels(now_s);
  j["last_bad"] = last_bad_.empty() ? json() : json(last_bad_);
  return j;
}

std::string MonitorState::render_line(double now_s) const {
  std::string s = "t " + (session_utime_ ? clock_text(secs(*session_utime_)) : std::string("-"));
  s += " | safety " + (safety_ ? safety_state_name(safety_->state) : std::string("-"));
  if (transition_)
    s += " (last " + safety_state_name(transition_->from) + "->" + safety_state_name(transition_->to) + " " +
         safety_cause_name(transition_->cause) + ")";
  if (lift_)
    s += " | lift " + lift_mode_name(lift_->mode) + " " + num(lift_->position_m, "%.3f") + " m " +
         num(lift_->force_n, "%.1f") + " N r " + num(lift_->support_ratio) + " b " + num(lift_->beta);
  if (force_) s += " | harness " + num(force_->force_n, "%.1f") + " N";
  if (treadmill_)
    s += " | belt " + num(treadmill_->commanded_speed_mps) + "/" + num(treadmill_->actual_speed_mps) + " m/s";
  if (protocol_) s += " | phase " + (protocol_->phase.empty() ? std::string("-") : protocol_->phase);
  int ok = 0;
  for (int k = 0; k < kSensors; ++k) ok += imu_health(k, now_s) == "ok";
  s += " | imu " + std::to_string(ok) + "/5 ok";
  s += " | msgs " + std::to_string(messages_);
  const auto silent = silent_channels(now_s);
  if (!silent.empty()) s += " | SILENT " + join(silent, ",", "");
  return s;
}

}  // namespace bws::monitor
