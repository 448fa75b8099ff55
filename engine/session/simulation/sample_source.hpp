#pragma once
// Where a session's 100 Hz samples come from. `bws simulate` and `bws run`
// walk the virtual walker and measure it with the simulated IMUs
// (WalkerSource, below); `bws replay` reads them back from a recorded log
// (session/replay/log_source.hpp). Everything after this point — calibration,
// joint angles, segmentation, estimation, the lift — is the same code either
// way, which is what makes a replay a test of the engine and not of a copy.
//
// Inputs : the session's sample clock (next(t_s) is called once per sample,
//          at t_s = k / rate_hz) and the belt speed the session asks for.
// Outputs: per sample, the IMU frame and, when the source knows it, the truth
//          (the walker's own pose and CoM height, or a recorded BWS_TRUTH) and
//          the insole loads.

#include "subject/imu_sim.hpp"
#include "subject/walker.hpp"

#include <cstdint>
#include <string>

namespace bws::session {

struct SourceSample {
  // Pose, CoM height, contacts, events: the walker's sample, or one filled from
  // the recording (fields the recording does not carry stay at their defaults).
  const subject::WalkerSample* walker = nullptr;
  const subject::ImuSimulator::Output* imu = nullptr;
  bool has_truth = false;  // walker->angles, com_height_m, phase, cycle, events are real
  bool has_foot = false;   // walker->heel_load_n / forefoot_load_n are real
};

class SampleSource {
 public:
  virtual ~SampleSource() = default;
  // The sample at session time t_s (the k-th call gets t_s = k / rate_hz).
  // False: the source has no more samples (end of a recording).
  virtual bool next(double t_s, SourceSample& out) = 0;
  // The session asks for this belt speed [m/s]: the walker adapts its strides;
  // a recording walked what it walked and ignores it.
  virtual void request_speed(double speed_mps) = 0;
  // The belt speed the pipeline takes as the walking speed (gait cycle record,
  // LSTM input) [m/s].
  virtual double speed_mps() const = 0;
  // The subject's standing pelvis (hip-joint-centre) height [m].
  virtual double standing_pelvis_m() const = 0;
  // The manifest's "parameters" entry for this source.
  virtual std::string kind() const = 0;  // "walker", "log", "imu_bus"
  // True for live sensors, which sample the world as it happens: the session
  // clock must then stay on the wall clock, so a control tick the schedule
  // skips (an overrun) is skipped in session time too, instead of making the
  // session clock fall behind the world's.
  virtual bool paced_by_world() const { return false; }
  // How old the orientations of a sample are [s]: the sample at t holds what
  // the sensors measured at t - latency (a live rig's receiver waits 30 ms
  // for every sensor's frame). The estimator places the predicted cycle, and
  // so the VCHA trajectory, that much earlier: where the gait cycle really
  // ended, not where the delayed stream showed it.
  virtual double sensing_latency_s() const { return 0.0; }
};

// The virtual walker and its five simulated IMUs, each seeded from the session seed.
class WalkerSource final : public SampleSource {
 public:
  WalkerSource(const subject::WalkerConfig& walker, const MountingConfig& mounting,
               const subject::ImuErrorModel& imu, uint64_t seed);
  bool next(double t_s, SourceSample& out) override;
  void request_speed(double speed_mps) override;
  double speed_mps() const override { return walker_.config().speed_mps; }
  double standing_pelvis_m() const override { return walker_.body().leg_length_m; }
  std::string kind() const override { return "walker"; }

 private:
  subject::VirtualWalker walker_;
  subject::ImuSimulator imu_;
};

}  // namespace bws::session
