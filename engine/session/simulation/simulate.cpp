#include "session/simulation/simulate.hpp"

#include "bws/foot_contact_t.hpp"
#include "bws/gait_cycle_t.hpp"
#include "bws/gait_event_t.hpp"
#include "bws/imu_sample_t.hpp"
#include "bws/joint_angles_t.hpp"
#include "bws/console_event_t.hpp"
#include "bws/protocol_event_t.hpp"
#include "bws/treadmill_t.hpp"
#include "bws/truth_t.hpp"
#include "core/clock.hpp"
#include "core/error.hpp"
#include "core/rotation.hpp"
#include "kinematics/angles.hpp"
#include "kinematics/calibration.hpp"
#include "kinematics/readers.hpp"
#include "kinematics/recording.hpp"
#include "kinematics/segmentation.hpp"
#include "session/capture/session_writer.hpp"
#include "bws/loop_stats_t.hpp"
#include "session/control/lateness.hpp"
#include "session/control/message_ring.hpp"
#include "session/control/publisher.hpp"
#include "session/simulation/com_estimator.hpp"
#include "session/supervisor/safety_message.hpp"
#include "session/supervisor/shutdown.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>

namespace bws::session {
namespace {

using nlohmann::json;

constexpr double kCalibrationMarginS = 0.2;  // leave the last moments before gait onset out
constexpr double kInterruptSettleS = 2.0;      // hold time after SIGINT/SIGTERM before the session ends
constexpr int kRingSlots = 8192;               // ~8 s of messages at 1 kHz control
constexpr int kRingSlotBytes = 4096;           // above the largest message (MessageRing::largest_fixed_message)

std::string fmt_seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}


const char* profile_name(subject::Profile p) { return p == subject::Profile::Healthy ? "healthy" : "hemiplegic"; }
const char* lovett_name(subject::Lovett l) { return l == subject::Lovett::III ? "III" : "IV"; }

json quat_json(const Eigen::Quaterniond& q) { return json::array({q.w(), q.x(), q.y(), q.z()}); }

json options_json(const SimulateOptions& o) {
  const auto& w = o.walker;
  json mounting = json::object();
  for (int k = 0; k < kNumSegments; ++k)
    mounting[segment_name(static_cast<Segment>(k))] = format_mounting(o.mounting.sensor[k]);
  json j = {
      {"sample_source", o.source ? o.source->kind() : std::string("walker")},
      {"speed_mps", w.speed_mps},
      {"profile", profile_name(w.profile)},
      {"severity", lovett_name(w.severity)},
      {"paretic_side", std::string(1, side_letter(w.paretic_side))},
      {"height_m", w.body.height_m},
      {"leg_ratio", w.body.leg_ratio},
      {"mass_kg", w.body.mass_kg},
      {"variability", w.variability},
      {"stand_s", w.stand_s},
      {"rate_hz", w.rate_hz},
      {"duration_s", o.duration_s},
      {"realtime", o.realtime},
      {"sensing_latency_s", o.source ? o.source->sensing_latency_s() : 0.0},
      {"nominal_mounting", mounting},
  };
  // The IMU error model and the gait variability make the virtual walker's
  // samples; recorded or live samples were not made with them.
  if (!o.source) {
    j["imu_errors"] = o.imu.to_json();
  } else {
    j.erase("variability");
  }
  return j;
}

void fill_angles(const LegAngles& a, double (&hip)[2][3], double (&knee)[2][3]) {
  for (int s = 0; s < 2; ++s) {
    hip[s][0] = deg(a.hip[s].flexion);
    hip[s][1] = deg(a.hip[s].adduction);
    hip[s][2] = deg(a.hip[s].rotation);
    knee[s][0] = deg(a.knee[s].flexion);
    knee[s][1] = deg(a.knee[s].adduction);
    knee[s][2] = deg(a.knee[s].rotation);
  }
}

int8_t event_kind(kinematics::EventKind k) {
  switch (k) {
    case kinematics::EventKind::HeelStrike: return gait_event_t::KIND_HEEL_STRIKE;
    case kinematics::EventKind::ToeOff: return gait_event_t::KIND_TOE_OFF;
    case kinematics::EventKind::HipPeak: return gait_event_t::KIND_HIP_PEAK;
  }
  return gait_event_t::KIND_HIP_PEAK;
}

int8_t truth_event_bit(subject::GaitEvent::Kind k) {
  switch (k) {
    case subject::GaitEvent::Kind::HeelStrike: return truth_t::EVENT_HEEL_STRIKE;
    case subject::GaitEvent::Kind::ToeOff: return truth_t::EVENT_TOE_OFF;
    case subject::GaitEvent::Kind::HipPeak: return truth_t::EVENT_HIP_PEAK;
  }
  return 0;
}

// Running RMSE of estimated against true flexion, both sides.
struct Rmse {
  double sum = 0.0;
  long n = 0;
  void add(double err_rad) {
    sum += err_rad * err_rad;
    ++n;
  }
  double deg_value() const { return n ? deg(std::sqrt(sum / static_cast<double>(n))) : std::nan(""); }
};

class SimulationRun final : public SessionControl {
 public:
  SimulationRun(const SimulateOptions& o, std::time_t start_utc)
      : opt_(o),
        own_source_(o.source ? nullptr : std::make_unique<WalkerSource>(o.walker, o.mounting, o.imu, o.seed)),
        source_(o.source ? o.source : own_source_.get()),
        writer_(writer_options(o, start_utc)),
        // Batch runs wait for the publisher instead of dropping (the log must not
        // depend on disk speed); real-time runs drop and count.
        ring_(kRingSlots, kRingSlotBytes,
              o.realtime ? control::MessageRing::WhenFull::Drop : control::MessageRing::WhenFull::Wait),
        publisher_(ring_, writer_, o.live_lcm_url) {
    standing_.reserve(static_cast<size_t>(o.walker.stand_s * o.walker.rate_hz) + 1);
    if (!o.imu_csv.empty()) {
      recording_.source = o.imu_csv;
      recording_.frames.reserve(static_cast<size_t>(o.duration_s * o.walker.rate_hz) + 1);
    }
    if (!o.model_path.empty()) {
      estimator_ = std::make_unique<ComEstimator>(o.model_path, o.walker.body.height_m, o.walker.body.leg_ratio,
                                                  !o.realtime);
      estimator_->set_sensing_latency_s(source_->sensing_latency_s());
      writer_.set_manifest("model", {{"path", o.model_path}, {"id", estimator_->model_id()}});
    }
    if (o.lift) {
      LiftSubject subject;
      subject.mass_kg = o.walker.body.mass_kg;
      subject.height_m = o.walker.body.height_m;
      subject.standing_pelvis_m = source_->standing_pelvis_m();
      subject.stand_s = o.walker.stand_s;
      // A protocol sets the belt: it stands until the protocol asks, instead
      // of taking the walker's first speed for a sample at gait onset.
      subject.speed_mps = o.driver && o.driver->sets_the_belt() ? 0.0 : o.walker.speed_mps;
      lift_ = std::make_unique<LiftSession>(*o.lift, subject, Rng(o.seed).fork(3).next_u64(), ring_);
      install_safety_formatters(publisher_, o.lift->device);
      writer_.set_manifest("device_config", {{"name", o.lift->device.name}, {"source", o.lift->device.source}});
    }
    if (o.manifest_extra.is_object())
      for (auto it = o.manifest_extra.begin(); it != o.manifest_extra.end(); ++it) writer_.set_manifest(it.key(), it.value());
    publisher_.start();
  }

  // Control ticks per walker sample (1 without a lift).
  int ticks_per_sample() const {
    if (!lift_) return 1;
    const double ratio = lift_->control_rate_hz() / opt_.walker.rate_hz;
    const int n = static_cast<int>(std::lround(ratio));
    if (n < 1 || std::abs(ratio - n) > 1e-9)
      throw Error("the control rate (" + std::to_string(lift_->control_rate_hz()) +
                  " Hz) must be a whole multiple of the walker rate (" + std::to_string(opt_.walker.rate_hz) + " Hz)");
    return n;
  }

  void start_lift() {
    if (lift_) lift_->start(0);
    if (opt_.driver) opt_.driver->start(*this);
  }

  // ---- SessionControl: what a driver (protocol) may do, between ticks ----
  double now_s() const override { return static_cast<double>(last_utime_) * 1e-6; }
  int64_t now_us() const override { return last_utime_; }
  const std::string& session_dir() const override { return writer_.dir(); }
  uint64_t seed() const override { return opt_.seed; }
  LiftSession* lift() override { return lift_.get(); }
  control::SessionGate& gate() override { return gate_; }
  ImuHealth imu(Segment seg) const override {
    const auto k = static_cast<size_t>(index(seg));
    ImuHealth h;
    if (last_valid_us_[k] >= 0) h.age_s = static_cast<double>(last_utime_ - last_valid_us_[k]) * 1e-6;
    h.healthy = last_valid_us_[k] >= 0 && h.age_s <= kImuHealthyAgeS;
    h.rate_hz = valid_last_second_[k];
    h.q_xyzw = last_q_xyzw_[k];
    return h;
  }
  const kinematics::AngleSample* angles() const override { return calibrated() ? &angles_ : nullptr; }
  int cycles(Side side) const override { return summary_.cycles[index(side)]; }
  const com_prediction_t* last_prediction() const override { return have_prediction_ ? &last_prediction_ : nullptr; }
  std::string model_id() const override { return estimator_ ? estimator_->model_id() : std::string(); }
  void swap_model(const std::string& path) override {
    if (!estimator_) throw no_model();
    estimator_->swap_model(path);
    swapped();
  }
  void swap_model(StagedModel&& staged) override {
    if (!estimator_) throw no_model();
    estimator_->swap_model(std::move(staged));
    swapped();
  }
  static Error no_model() { return Error("swap_model: this session runs without a CoM model (no --model)"); }
  void swapped() {
    protocol_event(current_phase_, protocol_event_t::KIND_LOG, "model swapped to " + estimator_->model_id(), last_utime_);
  }
  void protocol_event(int8_t kind, const std::string& phase, const std::string& text) override {
    if (kind == protocol_event_t::KIND_PHASE_START) current_phase_ = phase;
    protocol_event(phase.empty() ? current_phase_ : phase, kind, text, last_utime_);
  }
  void report_clip(const std::string& text) override {
    if (!lift_) return;
    ring_.push(supervisor::format_request_clip(last_utime_, lift_->safety_state(), text, lift_->device()));
  }
  void capture_start(const std::string& segment) override {
    if (!open_segment_.empty()) capture_stop();
    open_segment_ = segment;
    segment_start_s_ = now_s();
    protocol_event(current_phase_, protocol_event_t::KIND_MARK, "capture start " + segment, last_utime_);
  }
  void capture_stop() override {
    if (open_segment_.empty()) return;
    segments_.push_back({{"name", open_segment_}, {"phase", current_phase_}, {"start_s", segment_start_s_},
                         {"end_s", now_s()}});
    protocol_event(current_phase_, protocol_event_t::KIND_MARK, "capture stop " + open_segment_, last_utime_);
    open_segment_.clear();
  }

  void console_event(int8_t kind, const std::string& text) override {
    console_event_t e{};
    e.utime = last_utime_;
    e.kind = kind;
    // A slot holds kRingSlotBytes: a longer reply is cut (and says so) rather than dropped.
    constexpr size_t kMaxText = kRingSlotBytes - 64;
    e.text = text.size() <= kMaxText ? text : text.substr(0, kMaxText - 16) + " ... (cut)";
    ring_.push(e);
  }

  // A control tick between walker samples (lift only).
  void control_tick(int64_t utime) {
    if (lift_) lift_->tick(utime);
    last_utime_ = utime;
  }

  bool capture_failed() const { return publisher_.failed(); }

  // BWS_LOOP, once per second of session time: lateness over the window,
  // overruns and the ring's health.
  void publish_loop_stats(int64_t utime, const PeriodicSchedule& schedule, control::LatenessHistogram& lateness,
                          double tick_max_us) {
    loop_stats_t m{};
    m.utime = utime;
    m.period_s = static_cast<double>(schedule.period_ns()) * 1e-9;
    m.ticks = static_cast<int64_t>(schedule.ticks());
    m.overruns = static_cast<int64_t>(schedule.overruns());
    m.lateness_p50_us = lateness.quantile_us(0.5);
    m.lateness_p99_us = lateness.quantile_us(0.99);
    m.lateness_max_us = lateness.max_us();
    m.tick_max_us = tick_max_us;
    m.ring_dropped = ring_.dropped();
    // In batch runs ring occupancy depends on thread timing, so it stays out
    // of the log, which must be identical for the same inputs.
    m.ring_high_water = opt_.realtime ? ring_.high_water() : 0;
    m.ring_capacity = ring_.capacity();
    ring_.push(m);
    lateness.reset();
  }

  // What the IMUs deliver: the source's samples, or none at all while an
  // injected imu_dropout lasts (BWS_IMU shows them dropped, kinematics holds
  // its last angles, the supervisor sees stale sensors). Copied into a member:
  // no allocation.
  const subject::ImuSimulator::Output& sensors_as_delivered(const subject::ImuSimulator::Output& measured) {
    if (!lift_ || !lift_->imus_dropped()) return measured;
    silent_ = measured;
    silent_.frame.valid.fill(false);
    return silent_;
  }

  // One sample at t_s; false when the source has run out (end of a recording).
  bool step(double t_s, uint64_t overruns) {
    // The subject walks at the belt speed the session asks for (the walker's
    // strides adapt over the next two, like the belt's ramp).
    if (lift_ && lift_->walking()) source_->request_speed(lift_->requested_belt_speed());
    SourceSample in;
    if (!source_->next(t_s, in)) return false;
    const subject::WalkerSample& s = *in.walker;
    const subject::ImuSimulator::Output& m = sensors_as_delivered(*in.imu);
    has_truth_ = in.has_truth;
    const int64_t utime = seconds_to_us(s.t_s);
    update_imu_health(m, utime);
    publish_imu(m, utime);
    if (in.has_truth) publish_truth(s, utime);
    if (in.has_foot) publish_foot(s, utime);
    if (n_ % 10 == 0 && !lift_) publish_treadmill(utime);  // with a lift, the lift loop reports the belt
    if (!opt_.imu_csv.empty()) recording_.frames.push_back(m.frame);

    if (!calibrated()) {
      if (s.t_s < opt_.walker.stand_s - kCalibrationMarginS) standing_.push_back(m.frame);
      else calibrate(utime);
    }
    if (calibrated()) track(s, m.frame, utime);
    if (estimator_) {
      if (const com_prediction_t* p = estimator_->poll(utime)) {
        ring_.push(*p);
        last_prediction_ = *p;
        have_prediction_ = true;
        if (lift_) lift_->on_prediction(*p, estimator_->active_start_s(), utime);
      }
      if (s.walking && in.has_truth) estimator_->score(s.t_s, s.com_height_m);
    }
    if (lift_) {
      // The pelvis path moves the simulated harness; a recorded plant ignores it.
      lift_->on_walker_sample(s.t_s, s.com_height_m);
      lift_->on_imu_samples(utime, m.frame.valid);
      lift_->tick(utime);
    }
    if (opt_.driver) drive();
    for (int i = 0; i < s.n_events; ++i)
      if (s.events[i].kind == subject::GaitEvent::Kind::HipPeak) ++summary_.true_cycles[index(s.events[i].side)];
    overruns_ = overruns;
    ++n_;
    return true;
  }

  // SIGINT / SIGTERM: the operator's pause; the session holds, then ends.
  void pause() {
    if (lift_) lift_->pause();
  }
  void capture_lost() {
    if (lift_) lift_->capture_lost();
  }
  bool holding() const { return !lift_ || lift_->safety_state() >= supervisor::SafeState::Hold; }

  // The driver has finished: the belt stops, the lift keeps its support.
  void begin_rest() {
    protocol_event(current_phase_, protocol_event_t::KIND_MARK, kSessionRestMark, last_utime_);
    if (lift_) lift_->end(last_utime_);
  }
  bool driver_finished() const { return opt_.driver && opt_.driver->finished(); }

  // The session ends here: its driver waits past the maximum duration
  // (SimulateOptions::cut_when_idle_past_end). Said in the manifest, since a
  // kept session otherwise looks as if it had run its full length.
  void cut_idle(const IdleCut& cut) {
    writer_.set_manifest("idle_cut", {{"at_s", cut.at_s}, {"wait_seen_s", cut.seen_s},
                                      {"wait_ends_s", cut.until_s}, {"cycles", cut.cycles}, {"site", cut.site},
                                      {"max_duration_s", opt_.duration_s}});
  }

  // The earliest session time the driver's wait can end, seen at t_s: a time
  // wait's end; for a cycle wait, the segmenter's refractory period between
  // two hip peaks of one leg (both legs interleave for side "any") bounds
  // how soon the cycles can come; -inf when neither.
  double earliest_end_s(const DriverWait& w, double t_s) const {
    if (std::isfinite(w.until_s)) return w.until_s;
    if (w.cycles <= 0.0 || !segmenter_) return -std::numeric_limits<double>::infinity();
    const double per_leg = w.either_side ? std::ceil(w.cycles / 2.0) : w.cycles;
    return t_s + (per_leg - 1.0) * segmenter_->options().refractory_s;
  }

  SimulateSummary finish(std::time_t end_utc, const std::string& outcome) {
    if (opt_.driver) {
      opt_.driver->end(*this, outcome);
      capture_stop();
    }
    if (!segments_.empty()) writer_.set_manifest("segments", segments_);
    summary_.duration_s = now_s();
    if (lift_) lift_->end(last_utime_);
    protocol_event("end", protocol_event_t::KIND_SESSION_END, "simulation complete", last_utime_);
    publisher_.stop();  // everything pushed is recorded before the manifest is final
    summary_.ring_dropped = ring_.dropped();
    if (lift_) {
      summary_.lift = lift_->summary();
      writer_.set_manifest("lift", summary_.lift);
    }
    if (publisher_.failed()) summary_.capture_error = publisher_.error();
    summary_.hip_flexion_rmse_deg = hip_rmse_.deg_value();
    summary_.knee_flexion_rmse_deg = knee_rmse_.deg_value();
    summary_.overruns = overruns_;
    summary_.events_logged = writer_.event_count();
    if (estimator_) {
      summary_.predictions = estimator_->predictions();
      summary_.prediction_rmse_mm = estimator_->rmse_mm();
      summary_.prediction_max_error_mm = estimator_->max_error_mm();
      summary_.handoff_median_ms = estimator_->median_latency_ms();
      summary_.handoff_max_ms = estimator_->max_latency_ms();
      writer_.set_manifest("estimation", {{"model", estimator_->model_id()},
                                          {"predictions", summary_.predictions},
                                          {"rmse_vs_truth_mm", summary_.prediction_rmse_mm},
                                          {"max_error_vs_truth_mm", summary_.prediction_max_error_mm},
                                          {"speed_clamped", estimator_->speed_clamped()},
                                          {"handoff_ms_median", summary_.handoff_median_ms},
                                          {"handoff_ms_max", summary_.handoff_max_ms}});
    }
    summary_.session_dir = writer_.dir();
    writer_.set_manifest("results", {{"cycles_r", summary_.cycles[0]},
                                     {"cycles_l", summary_.cycles[1]},
                                     {"true_hip_peaks_r", summary_.true_cycles[0]},
                                     {"true_hip_peaks_l", summary_.true_cycles[1]},
                                     {"hip_flexion_rmse_deg", summary_.hip_flexion_rmse_deg},
                                     {"knee_flexion_rmse_deg", summary_.knee_flexion_rmse_deg},
                                     {"realtime_overruns", overruns_},
                                     {"ring_dropped", summary_.ring_dropped},
                                     {"ring_high_water", ring_.high_water()}});
    if (!summary_.capture_error.empty())
      throw Error("capture failed: " + summary_.capture_error +
                  (lift_ ? std::string("; the lift is in ") + supervisor::safe_state_name(lift_->safety_state()) : ""));
    if (opt_.manifest_at_end) {
      const json extra = opt_.manifest_at_end();
      for (auto it = extra.begin(); it != extra.end(); ++it) writer_.set_manifest(it.key(), it.value());
    }
    summary_.outcome = outcome;
    writer_.finish(outcome, end_utc);
    if (!opt_.imu_csv.empty()) {
      kinematics::check_timing(recording_);
      kinematics::write_imu_csv(opt_.imu_csv, recording_);
    }
    return summary_;
  }

 private:
  static constexpr double kImuHealthyAgeS = 0.1;

  bool calibrated() const { return angles_from_imu_ != nullptr; }

  // Per sensor: the last valid sample and the valid samples of the last whole second.
  void update_imu_health(const subject::ImuSimulator::Output& m, int64_t utime) {
    const int64_t second = utime / 1000000;
    if (second != health_second_) {
      valid_last_second_ = valid_this_second_;
      valid_this_second_.fill(0);
      health_second_ = second;
    }
    for (size_t k = 0; k < static_cast<size_t>(kNumSegments); ++k) {
      if (!m.frame.valid[k]) continue;
      last_valid_us_[k] = utime;
      ++valid_this_second_[k];
      const Eigen::Quaterniond& q = m.frame.q_ws[k];
      last_q_xyzw_[k] = {q.x(), q.y(), q.z(), q.w()};
    }
  }

  // The driver's turn, once per walker sample: safety transitions first, then the step.
  void drive() {
    if (lift_) {
      const supervisor::SafeState st = lift_->safety_state();
      if (st != last_state_) {
        safety_state_t t = supervisor::format_state(lift_->loop().supervisor().snapshot(), lift_->device());
        t.utime = last_utime_;
        t.previous_state = static_cast<int8_t>(last_state_);
        last_state_ = st;
        opt_.driver->on_safety(*this, t);
      }
    }
    opt_.driver->on_sample(*this);
  }

  static capture::SessionOptions writer_options(const SimulateOptions& o, std::time_t start_utc) {
    capture::SessionOptions w;
    w.out_dir = o.out_dir;
    w.kind = o.kind;
    w.seed = o.seed;
    w.start_utc = start_utc;
    w.new_name_if_taken = true;  // two runs in the same second get two folders
    w.write_csv = o.write_csv;
    // The capture bound (data on disk within 100 ms, fsynced) is for sessions
    // in real time, where a person is in the harness. A batch run (simulation,
    // replay, check) goes 100-1000x faster than real time: flushing every
    // 50 ms of session time would mean thousands of writes and fsyncs per
    // second of wall time for nothing (a crashed batch run is run again), so
    // it flushes every second of session time or 20 000 events, writes a CSV
    // file once it has 1 MiB for it, and leaves the page cache to the kernel.
    if (!o.realtime) {
      w.flush_interval_us = 1000000;
      w.flush_max_events = 20000;
      w.fsync_on_flush = false;
      w.csv_write_bytes = 1 << 20;
    }
    w.parameters = options_json(o);
    return w;
  }

  void calibrate(int64_t utime) {
    if (standing_.size() < 2)
      throw Error("the standing window (" + fmt_seconds(opt_.walker.stand_s) + ") is too short to calibrate; " +
                  (opt_.kind == "replay" ? "the recording's parameters.stand_s must be at least 1.5 s"
                                         : "use --stand of at least 1.5 s"));
    const kinematics::TimeWindow window{standing_.front().t_s, standing_.back().t_s + 1.0 / opt_.walker.rate_hz};
    const kinematics::Calibration cal =
        kinematics::calibrate_static(standing_, window, opt_.mounting, {}, std::nullopt, "simulated IMUs");
    angles_from_imu_ = std::make_unique<kinematics::JointAngleEstimator>(cal.q_sb);
    segmenter_ = std::make_unique<kinematics::GaitSegmenter>(opt_.walker.rate_hz);
    summary_.warnings = cal.warnings;
    json q = json::object();
    for (int k = 0; k < kNumSegments; ++k) q[segment_name(static_cast<Segment>(k))] = quat_json(cal.q_sb[k]);
    writer_.set_manifest("calibration", {{"method", "static standing (eq. 1), heading from pelvis sensor mounting"},
                                         {"window_s", json::array({window.t0, window.t1})},
                                         {"heading_deg", deg(cal.heading_rad)},
                                         {"q_sb_wxyz", q},
                                         {"warnings", cal.warnings}});
    protocol_event("calibration", protocol_event_t::KIND_PHASE_END,
                   "standing calibration over " + std::to_string(standing_.size()) + " samples", utime);
    protocol_event("walking", protocol_event_t::KIND_PHASE_START, "walking", utime);
    standing_.clear();
  }

  void track(const subject::WalkerSample& s, const ImuFrame& frame, int64_t utime) {
    angles_from_imu_->compute(frame, angles_);
    joint_angles_t j{};
    j.utime = utime;
    fill_angles(angles_.angles, j.hip_deg, j.knee_deg);
    for (int k = 0; k < 2; ++k) j.valid[k] = angles_.hip_valid[k] && angles_.knee_valid[k];
    ring_.push(j);
    if (s.walking && has_truth_) {
      for (int k = 0; k < 2; ++k) {
        if (angles_.hip_valid[k]) hip_rmse_.add(angles_.angles.hip[k].flexion - s.angles.hip[k].flexion);
        if (angles_.knee_valid[k]) knee_rmse_.add(angles_.angles.knee[k].flexion - s.angles.knee[k].flexion);
      }
    }
    segmenter_->push(angles_);
    for (int i = 0; i < segmenter_->n_events(); ++i) {
      const kinematics::GaitEventRecord& e = segmenter_->event(i);
      gait_event_t g{};
      g.utime = utime;
      g.side = static_cast<int8_t>(index(e.side));
      g.kind = event_kind(e.kind);
      g.t_s = e.t_s;
      g.cycle_index = e.cycle;
      ring_.push(g);
    }
    for (int i = 0; i < segmenter_->n_cycles(); ++i) {
      const kinematics::GaitCycle& c = segmenter_->cycle(i);
      publish_cycle(c, utime);
      // The LSTM is fed the non-paretic leg (for a healthy subject: the side
      // opposite the nominal paretic one).
      if (estimator_ && c.side != opt_.walker.paretic_side) estimator_->on_cycle(c, source_->speed_mps(), utime);
      // The predicted leg's cycle ended: the prediction-missing watchdog counts from here.
      if (lift_ && c.side != opt_.walker.paretic_side) lift_->on_cycle_end(utime);
      if (opt_.driver) opt_.driver->on_cycle(*this, c, c.side == opt_.walker.paretic_side);
    }
  }

  void publish_cycle(const kinematics::GaitCycle& c, int64_t utime) {
    gait_cycle_t g{};
    g.utime = utime;
    g.side = static_cast<int8_t>(index(c.side));
    g.index = c.index;
    g.start_s = c.t_start_s;
    g.end_s = c.t_end_s;
    g.duration_s = c.duration_s;
    g.stance_pct = c.stance_pct;
    g.hip_rom_deg = deg(c.hip_rom_rad);
    g.knee_rom_deg = deg(c.knee_rom_rad);
    g.speed_mps = source_->speed_mps();
    for (int i = 0; i < kinematics::kCyclePoints; ++i) {
      g.hip_flexion_deg[i] = deg(c.hip_flexion[i]);
      g.knee_flexion_deg[i] = deg(c.knee_flexion[i]);
    }
    ring_.push(g);
    ++summary_.cycles[index(c.side)];
  }

  void publish_imu(const subject::ImuSimulator::Output& m, int64_t utime) {
    for (int k = 0; k < kNumSegments; ++k) {
      imu_sample_t x{};
      x.utime = utime;
      x.device_time_us = seconds_to_us(m.device_time_s[k]);
      x.receive_time_us = utime;
      x.sequence = static_cast<int32_t>(n_);
      x.sensor_id = static_cast<int8_t>(k);
      const Eigen::Quaterniond& q = m.frame.q_ws[k];
      x.q_ws[0] = q.w();
      x.q_ws[1] = q.x();
      x.q_ws[2] = q.y();
      x.q_ws[3] = q.z();
      // The paper's IMUs send orientation only; rates and forces are not simulated.
      for (int a = 0; a < 3; ++a) x.gyro_radps[a] = x.accel_mps2[a] = std::nan("");
      x.status = m.frame.valid[k] ? 0 : imu_sample_t::STATUS_DROPPED;
      ring_.push(x);
    }
    last_utime_ = utime;
  }

  void publish_truth(const subject::WalkerSample& s, int64_t utime) {
    truth_t t{};
    t.utime = utime;
    fill_angles(s.angles, t.hip_deg, t.knee_deg);
    t.com_height_m = s.com_height_m;
    t.walking_speed_mps = source_->speed_mps();
    for (int k = 0; k < 2; ++k) {
      t.gait_phase[k] = s.phase[k];
      t.cycle_index[k] = s.cycle[k];
      t.stance[k] = s.contact[k];
      t.events[k] = 0;
    }
    for (int i = 0; i < s.n_events; ++i)
      t.events[index(s.events[i].side)] = static_cast<int8_t>(t.events[index(s.events[i].side)] | truth_event_bit(s.events[i].kind));
    ring_.push(t);
  }

  void publish_foot(const subject::WalkerSample& s, int64_t utime) {
    // Insole contact threshold: 2 % of body weight per zone, a common choice
    // for force-sensing insoles that rejects sensor offset and swing noise.
    const double threshold_n = 0.02 * opt_.walker.body.mass_kg * 9.81;
    foot_contact_t f{};
    f.utime = utime;
    for (int k = 0; k < 2; ++k) {
      f.heel_n[k] = s.heel_load_n[k];
      f.forefoot_n[k] = s.forefoot_load_n[k];
      f.heel_contact[k] = s.heel_load_n[k] > threshold_n;
      f.forefoot_contact[k] = s.forefoot_load_n[k] > threshold_n;
      f.stance[k] = f.heel_contact[k] || f.forefoot_contact[k];
    }
    ring_.push(f);
  }

  void publish_treadmill(int64_t utime) {
    treadmill_t t{};
    t.utime = utime;
    t.commanded_speed_mps = t.actual_speed_mps = opt_.walker.speed_mps;
    t.running = true;
    ring_.push(t);
  }

  void protocol_event(const std::string& phase, int8_t kind, const std::string& text, int64_t utime) {
    protocol_event_t p{};
    p.utime = utime;
    p.phase_index = phase_index_;
    p.phase = phase;
    p.kind = kind;
    p.text = text;
    if (kind == protocol_event_t::KIND_PHASE_START) p.phase_index = ++phase_index_;
    ring_.push(p);
  }

  const SimulateOptions& opt_;
  control::SessionGate gate_;  // held by the session thread except while it waits for a tick
  std::unique_ptr<SampleSource> own_source_;  // the walker, unless the options bring a source
  SampleSource* source_;
  bool has_truth_ = false;  // the current sample carries the truth
  capture::SessionWriter writer_;
  control::MessageRing ring_;
  control::Publisher publisher_;
  std::unique_ptr<LiftSession> lift_;
  std::vector<ImuFrame> standing_;
  subject::ImuSimulator::Output silent_;  // the sensors during an injected imu_dropout
  kinematics::ImuRecording recording_;
  std::unique_ptr<kinematics::JointAngleEstimator> angles_from_imu_;
  std::unique_ptr<ComEstimator> estimator_;
  std::unique_ptr<kinematics::GaitSegmenter> segmenter_;
  kinematics::AngleSample angles_{};
  SimulateSummary summary_;
  Rmse hip_rmse_, knee_rmse_;
  int64_t n_ = 0;
  int64_t last_utime_ = 0;
  int phase_index_ = 0;
  uint64_t overruns_ = 0;
  // Driver state (SessionControl).
  std::array<int64_t, kNumSegments> last_valid_us_{{-1, -1, -1, -1, -1}};
  std::array<int, kNumSegments> valid_this_second_{}, valid_last_second_{};
  std::array<std::array<double, 4>, kNumSegments> last_q_xyzw_{};
  int64_t health_second_ = 0;
  com_prediction_t last_prediction_{};
  bool have_prediction_ = false;
  supervisor::SafeState last_state_ = supervisor::SafeState::Normal;
  std::string current_phase_ = "setup";
  std::string open_segment_;
  double segment_start_s_ = 0.0;
  json segments_ = json::array();
};

}  // namespace

SimulateSummary run_simulation(const SimulateOptions& options, Clock& clock, std::time_t start_utc) {
  // The walker's body model binds only when the walker makes the samples.
  if (options.source) options.walker.validate_without_body();
  else options.walker.validate();
  options.imu.validate();
  if (!(options.duration_s > options.walker.stand_s))
    throw Error("--duration (" + fmt_seconds(options.duration_s) + ") must be longer than the standing window (" +
                fmt_seconds(options.walker.stand_s) + ")");
  SimulationRun run(options, start_utc);
  // The session thread works under the gate and lets go of it only while it
  // waits for the next tick, when a driver's own thread may reach the session.
  std::lock_guard<control::SessionGate> working(run.gate());
  const int per_sample = run.ticks_per_sample();
  const double control_hz = options.walker.rate_hz * per_sample;
  const int64_t period_ns = static_cast<int64_t>(std::llround(1e9 / control_hz));
  const int64_t n = static_cast<int64_t>(std::floor(options.duration_s * options.walker.rate_hz)) * per_sample;
  run.start_lift();
  // The grid starts once the drives are up: their bring-up is not session time.
  PeriodicSchedule schedule(clock, period_ns);
  const bool world_paced = options.source && options.source->paced_by_world();
  int64_t last_sample = -1;
  // An interrupt pauses (hold), lets the lift come to rest for kInterruptSettleS
  // of session time, and ends the session cleanly: never mid-motion.
  int64_t stop_at = n;
  IdleCut idle_cut;  // seen_s >= 0 while the driver waits past the end; at_s >= 0 once cut
  bool interrupted = false;
  bool resting = false;  // the driver finished: rest, then end
  bool source_ended = false;  // a recording ran out
  // Loop health is measured on the wall clock in real time; in batch runs the
  // simulated clock never runs late, so the figures are zeros by construction.
  control::LatenessHistogram lateness;
  const int64_t stats_every = static_cast<int64_t>(std::llround(control_hz));
  double tick_max_us = 0.0;
  for (int64_t i = 0; i < stop_at; ++i) {
    if (i > 0) {
      control::SessionGate::Released waiting(run.gate());
      lateness.add(schedule.wait_next());
      if (world_paced) i = std::max(i, schedule.deadline_index());
    }
    const auto tick_start = options.realtime ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
    const bool capture_lost = run.capture_failed();
    if (!interrupted && (supervisor::shutdown_requested() || capture_lost)) {
      interrupted = true;
      if (capture_lost) run.capture_lost();  // hold, CAUSE_CAPTURE
      else run.pause();
      stop_at = std::min(n, i + static_cast<int64_t>(std::ceil(kInterruptSettleS * control_hz)));
    }
    const int64_t utime = static_cast<int64_t>(std::llround(static_cast<double>(i) * 1e6 / control_hz));
    if (i / per_sample != last_sample) {
      // The sample clock is k * (1 / rate), the walker's own formula, so
      // that a replayed recording sees bit-identical sample times. (Ticks
      // come one by one, so this is every per_sample-th tick, except in a
      // world-paced session that skipped the sample's own tick.)
      last_sample = i / per_sample;
      if (!run.step(static_cast<double>(last_sample) * (1.0 / options.walker.rate_hz), schedule.overruns())) {
        source_ended = true;
        break;
      }
      if (options.cut_when_idle_past_end && options.driver && !resting && !interrupted) {
        const double t_s = static_cast<double>(utime) * 1e-6;
        const DriverWait w = options.driver->waiting();
        const double until_s = run.earliest_end_s(w, t_s);
        if (until_s <= options.duration_s) {
          idle_cut = {};
        } else if (idle_cut.seen_s < 0.0) {
          idle_cut = {-1.0, t_s, until_s, w.cycles, options.driver->wait_site()};  // its grace starts
        } else if (t_s - idle_cut.seen_s >= options.idle_grace_s) {
          idle_cut.at_s = t_s;
          run.cut_idle(idle_cut);
          break;
        }
      }
    } else {
      run.control_tick(utime);
    }
    if (options.realtime)
      tick_max_us = std::max(
          tick_max_us, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - tick_start).count());
    if (!resting && !interrupted && run.driver_finished()) {
      resting = true;
      run.begin_rest();
      stop_at = std::min(n, i + 1 + static_cast<int64_t>(std::ceil(options.rest_s * control_hz)));
    }
    if (i > 0 && i % stats_every == 0) {
      run.publish_loop_stats(utime, schedule, lateness, tick_max_us);
      tick_max_us = 0.0;
      if (options.on_progress) options.on_progress(static_cast<double>(utime) * 1e-6);
    }
    if (resting && options.driver && options.driver->last_tick_us() >= 0 && utime >= options.driver->last_tick_us())
      break;
  }
  // A replay steered by its recording is complete when the recording is.
  const bool driver_done = resting || (source_ended && options.driver && options.driver->ends_with_source()) ||
                           (options.driver && options.driver->open_ended() && !source_ended);
  std::string outcome = interrupted                                  ? "interrupted"
                        : !options.driver || driver_done             ? "completed"
                        : source_ended                               ? "end_of_recording"
                                                                     : "max_duration";
  if (options.driver && !options.driver->failure().empty()) outcome = options.driver->failure();
  SimulateSummary summary = run.finish(std::time(nullptr), outcome);
  summary.idle_cut = idle_cut;
  return summary;
}

}  // namespace bws::session
