// Sensing latency (SampleSource::sensing_latency_s): a live rig's IMU stream
// is 30 ms late (the receiver waits for every sensor's frame), so the cycles
// it shows end 30 ms after they really ended. The estimator places the
// predicted cycle, and with it the VCHA trajectory, at the real end. Here the
// virtual walker's IMU frames are delayed by three samples while its truth is
// not: the prediction scored against the true CoM height is nearly as good as
// with no delay when the source states its latency, and worse when it does
// not (the 30 ms phase error the live path had).
#include "core/clock.hpp"
#include "session/simulation/sample_source.hpp"
#include "session/simulation/simulate.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <vector>

namespace bws::session {
namespace {

// The walker source with its IMU frames `delay` samples late, stamped with
// the session time they are delivered at (as a live rig's are); its truth is on time.
class DelayedImuSource final : public SampleSource {
 public:
  DelayedImuSource(const SimulateOptions& o, int delay, bool states_latency)
      : inner_(o.walker, o.mounting, o.imu, o.seed),
        delay_(delay),
        latency_s_(states_latency ? delay / o.walker.rate_hz : 0.0),
        held_(static_cast<size_t>(delay) + 1) {}
  bool next(double t_s, SourceSample& out) override {
    if (!inner_.next(t_s, out)) return false;
    held_[static_cast<size_t>(n_ % held_.size())] = *out.imu;
    const long oldest = n_ >= delay_ ? n_ - delay_ : 0;
    ++n_;
    late_ = held_[static_cast<size_t>(oldest % static_cast<long>(held_.size()))];
    late_.frame.t_s = t_s;  // on the session clock, as LiveImuSource stamps it: the stream is late
    out.imu = &late_;
    return true;
  }
  void request_speed(double v) override { inner_.request_speed(v); }
  double speed_mps() const override { return inner_.speed_mps(); }
  double standing_pelvis_m() const override { return inner_.standing_pelvis_m(); }
  std::string kind() const override { return "delayed_walker"; }
  double sensing_latency_s() const override { return latency_s_; }

 private:
  WalkerSource inner_;
  long delay_;
  double latency_s_;
  std::vector<subject::ImuSimulator::Output> held_;
  subject::ImuSimulator::Output late_;
  long n_ = 0;
};

struct Scored {
  int predictions = 0;
  double rmse_mm = 0;
  double manifest_latency_s = -1;
};

Scored run(int delay, bool states_latency) {
  test::TempDir out("bws-latency");
  SimulateOptions o;
  o.walker.profile = subject::Profile::Hemiplegic;
  o.walker.speed_mps = 1.0;
  o.duration_s = 30.0;
  o.seed = 11;
  o.out_dir = out.path().string();
  o.write_csv = false;
  o.model_path = BWS_DEFAULT_MODEL;
  DelayedImuSource source(o, delay, states_latency);
  o.source = &source;
  SimClock clock;
  const SimulateSummary s = run_simulation(o, clock, 1765540800);
  Scored r;
  r.predictions = s.predictions;
  r.rmse_mm = s.prediction_rmse_mm;
  r.manifest_latency_s =
      nlohmann::json::parse(std::ifstream(s.session_dir + "/manifest.json"))["parameters"]["sensing_latency_s"];
  return r;
}

TEST(SensingLatency, APredictionPlacedAtTheRealCycleEndScoresAsWithoutTheDelay) {
  const Scored on_time = run(0, true);
  const Scored stated = run(3, true);
  const Scored unstated = run(3, false);
  ASSERT_GE(on_time.predictions, 15);
  EXPECT_NEAR(stated.predictions, on_time.predictions, 1);
  EXPECT_DOUBLE_EQ(stated.manifest_latency_s, 0.03);
  EXPECT_DOUBLE_EQ(unstated.manifest_latency_s, 0.0);
  std::printf("prediction RMSE vs truth: on time %.3f mm, 30 ms late and stated %.3f mm, unstated %.3f mm (%d predictions)\n",
              on_time.rmse_mm, stated.rmse_mm, unstated.rmse_mm, on_time.predictions);
  // Measured (seeded; release and ASan alike): on time 4.741 mm, 30 ms late
  // and stated 4.805 mm, unstated 5.199 mm RMS; the unstated error grows with
  // the delay (6.358 mm at 60 ms), the stated one hardly (4.872 mm).
  EXPECT_LT(stated.rmse_mm, 1.03 * on_time.rmse_mm);
  EXPECT_GT(unstated.rmse_mm, 1.06 * on_time.rmse_mm);
  EXPECT_GT(unstated.rmse_mm - stated.rmse_mm, 0.2);
}

}  // namespace
}  // namespace bws::session
