#include "session/replay/log_source.hpp"

#include "core/clock.hpp"
#include "core/error.hpp"
#include "core/rotation.hpp"

#include <cmath>

namespace bws::replay {
namespace {

constexpr int32_t kUnusable = imu_sample_t::STATUS_DROPPED | imu_sample_t::STATUS_NON_UNIT |
                              imu_sample_t::STATUS_NAN | imu_sample_t::STATUS_STALE;

void angles_from(const double (&hip)[2][3], const double (&knee)[2][3], LegAngles& a) {
  for (size_t k = 0; k < 2; ++k) {
    a.hip[k] = {rad(hip[k][0]), rad(hip[k][1]), rad(hip[k][2])};
    a.knee[k] = {rad(knee[k][0]), rad(knee[k][1]), rad(knee[k][2])};
  }
}

}  // namespace

LogSampleSource::LogSampleSource(RecordedLog& log, double rate_hz, double stand_s, double standing_pelvis_m,
                                 double speed_mps)
    : log_(log),
      stand_s_(stand_s),
      standing_pelvis_m_(standing_pelvis_m),
      speed_mps_(speed_mps),
      half_period_us_(seconds_to_us(0.5 / rate_hz)) {
  if (!(rate_hz > 0.0)) throw Error("replay: sample rate must be positive, got " + std::to_string(rate_hz));
}

bool LogSampleSource::next(double t_s, session::SourceSample& out) {
  const int64_t t_us = seconds_to_us(t_s);
  const int64_t until = t_us + half_period_us_ - 1;  // [t - T/2, t + T/2)
  log_.fill_until(until);
  auto& q = log_.imu;
  while (!q.empty() && q.front().utime < t_us - half_period_us_) {
    q.pop_front();
    ++stats_.dropped_imu;
  }
  if (log_.drained(q)) return false;

  ImuFrame& f = imu_.frame;
  f.t_s = t_s;
  f.valid.fill(false);
  if (!q.empty() && q.front().utime <= until) {
    // One frame: the readings that share the first utime in the window.
    const int64_t u = q.front().utime;
    while (!q.empty() && q.front().utime == u) {
      const imu_sample_t& m = q.front();
      const auto k = static_cast<size_t>(m.sensor_id);
      if (m.sensor_id < 0 || m.sensor_id >= kNumSegments || f.valid[k]) {
        ++stats_.dropped_imu;
      } else {
        const Eigen::Quaterniond qs(m.q_ws[0], m.q_ws[1], m.q_ws[2], m.q_ws[3]);
        f.q_ws[k] = qs;
        imu_.device_time_s[k] = static_cast<double>(m.device_time_us) * 1e-6;
        const bool finite = std::isfinite(m.q_ws[0]) && std::isfinite(m.q_ws[1]) && std::isfinite(m.q_ws[2]) &&
                            std::isfinite(m.q_ws[3]);
        f.valid[k] = (m.status & kUnusable) == 0 && finite && std::abs(qs.norm() - 1.0) < 1e-3;
      }
      q.pop_front();
    }
    for (bool v : f.valid) stats_.invalid_sensor_samples += v ? 0 : 1;
  } else {
    ++stats_.gap_samples;
    stats_.invalid_sensor_samples += kNumSegments;
  }
  ++stats_.samples;

  subject::WalkerSample& s = sample_;
  s.t_s = t_s;
  s.walking = t_s >= stand_s_;
  s.n_events = 0;
  read_truth(until, t_us);
  read_foot(until);
  if (const treadmill_t* belt = RecordedLog::latest_due(log_.treadmill, t_us)) speed_mps_ = belt->commanded_speed_mps;
  out.walker = &s;
  out.imu = &imu_;
  out.has_truth = have_truth_;
  out.has_foot = have_foot_;
  return true;
}

double LogSampleSource::speed_mps() const {
  if (truth_speed_mps_ >= 0.0) return truth_speed_mps_;
  if (requested_mps_ >= 0.0) return requested_mps_;
  return speed_mps_;
}

// The recorded truth of this sample, if the log has one (simulated sessions).
void LogSampleSource::read_truth(int64_t until_us, int64_t t_us) {
  have_truth_ = false;
  auto& q = log_.truth;
  while (!q.empty() && q.front().utime <= until_us) {
    const truth_t& m = q.front();
    if (m.utime >= t_us - half_period_us_) {
      subject::WalkerSample& s = sample_;
      angles_from(m.hip_deg, m.knee_deg, s.angles);
      s.com_height_m = m.com_height_m;
      truth_speed_mps_ = m.walking_speed_mps;
      for (size_t k = 0; k < 2; ++k) {
        s.phase[k] = m.gait_phase[k];
        s.cycle[k] = m.cycle_index[k];
        s.contact[k] = m.stance[k];
        // Events happened in (t - dt, t]; the bit says which, t_s is the sample's.
        const struct {
          int8_t bit;
          subject::GaitEvent::Kind kind;
        } kinds[] = {{truth_t::EVENT_HEEL_STRIKE, subject::GaitEvent::Kind::HeelStrike},
                     {truth_t::EVENT_TOE_OFF, subject::GaitEvent::Kind::ToeOff},
                     {truth_t::EVENT_HIP_PEAK, subject::GaitEvent::Kind::HipPeak}};
        for (const auto& e : kinds)
          if ((m.events[k] & e.bit) && s.n_events < static_cast<int>(s.events.size()))
            s.events[static_cast<size_t>(s.n_events++)] = {e.kind, k == 0 ? Side::Right : Side::Left, sample_.t_s,
                                                            m.cycle_index[k]};
      }
      have_truth_ = true;
    }
    q.pop_front();
  }
}

void LogSampleSource::read_foot(int64_t until_us) {
  have_foot_ = false;
  auto& q = log_.foot;
  while (!q.empty() && q.front().utime <= until_us) {
    const foot_contact_t& m = q.front();
    for (size_t k = 0; k < 2; ++k) {
      sample_.heel_load_n[k] = m.heel_n[k];
      sample_.forefoot_load_n[k] = m.forefoot_n[k];
    }
    have_foot_ = true;
    q.pop_front();
  }
}

}  // namespace bws::replay
