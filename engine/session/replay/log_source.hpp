#pragma once
// LogSampleSource: the session's 100 Hz samples read back from a recorded log
// (the SampleSource of `bws replay`).
//
// Inputs : RecordedLog's BWS_IMU (five sensors per sample), and when present
//          BWS_TRUTH (simulated sessions), BWS_FOOT (insoles) and
//          BWS_TREADMILL (the belt speed the pipeline takes as walking speed).
// Outputs: at each sample time t_k = k / rate_hz, the IMU frame recorded
//          within half a period of t_k. A sensor missing from that frame, or
//          flagged (DROPPED, NON_UNIT, NAN, STALE) or non-finite, is invalid
//          for that sample, as it was live; a sample missing altogether (a gap,
//          or a region the reader skipped as corrupt) becomes an all-invalid
//          frame, so the session clock never slips against the recording.
//          Samples recorded more than half a period early or twice for one
//          t_k are dropped and counted.
// Ends   : when the log has no IMU samples left.

#include "session/replay/recorded_log.hpp"
#include "session/simulation/sample_source.hpp"

#include <cstdint>

namespace bws::replay {

struct LogSourceStats {
  int64_t samples = 0;         // frames delivered
  int64_t gap_samples = 0;     // frames with no recorded IMU sample at all
  int64_t invalid_sensor_samples = 0;  // sensor readings missing or flagged within a frame
  int64_t dropped_imu = 0;     // recorded readings that fitted no frame (early, duplicate sensor)
};

class LogSampleSource final : public session::SampleSource {
 public:
  // stand_s: the standing window (walking = t >= stand_s, as the walker's);
  // speed_mps: the belt speed until the log reports one.
  LogSampleSource(RecordedLog& log, double rate_hz, double stand_s, double standing_pelvis_m, double speed_mps);

  bool next(double t_s, session::SourceSample& out) override;
  // The recorded subject walked what it walked; the request only stands in
  // for the walking speed where the recording does not say it.
  void request_speed(double speed_mps) override { requested_mps_ = speed_mps; }
  // The walking speed the pipeline uses: the virtual walker's recorded speed
  // (BWS_TRUTH) if present, else the session's requested belt speed, else the
  // recorded commanded belt speed (BWS_TREADMILL), else the configured one.
  double speed_mps() const override;
  double standing_pelvis_m() const override { return standing_pelvis_m_; }
  std::string kind() const override { return "log"; }
  // The recorded session's sensing latency (its manifest's
  // parameters.sensing_latency_s): the recorded stream is as late as it was live.
  void set_sensing_latency_s(double latency_s) { sensing_latency_s_ = latency_s; }
  double sensing_latency_s() const override { return sensing_latency_s_; }
  const LogSourceStats& stats() const { return stats_; }

 private:
  void read_truth(int64_t until_us, int64_t t_us);
  void read_foot(int64_t until_us);

  RecordedLog& log_;
  double stand_s_, standing_pelvis_m_, speed_mps_;
  double truth_speed_mps_ = -1.0, requested_mps_ = -1.0;
  double sensing_latency_s_ = 0.0;
  int64_t half_period_us_;
  subject::WalkerSample sample_{};
  subject::ImuSimulator::Output imu_{};
  bool have_truth_ = false, have_foot_ = false;
  LogSourceStats stats_;
};

}  // namespace bws::replay
