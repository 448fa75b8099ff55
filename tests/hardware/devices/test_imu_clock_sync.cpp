// Device-clock alignment: offset and drift through one-way jitter, late
// frames, and clock jumps in both directions.
#include "core/error.hpp"
#include "core/rng.hpp"
#include "hardware/devices/imu_clock_sync.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace bws::devices {
namespace {

using Result = ImuClockSync::Result;

struct Stream {
  // Device clock: d = offset + t * (1 + drift); receive = t + min + Exp(mean).
  int64_t offset_us;
  double drift;
  int64_t min_us = 200;
  double jitter_mean_us = 1000;
  Rng rng{42};
  int64_t device(int64_t t) const { return offset_us + t + static_cast<int64_t>(std::llround(t * drift)); }
  int64_t receive(int64_t t) { return t + min_us + static_cast<int64_t>(-jitter_mean_us * std::log(1.0 - rng.uniform())); }
};

TEST(ImuClockSync, FollowsOffsetAndDriftThroughOneWayJitter) {
  ImuClockSync::Config cfg;
  cfg.min_latency_us = 200;
  ImuClockSync sync(cfg);
  Stream s{5'000'000, 80e-6};
  double worst = 0.0, mean_naive = 0.0;
  int n = 0;
  for (int64_t t = 0; t < 20'000'000; t += 10'000) {
    int64_t e = 0, j = 0;
    const int64_t r = s.receive(t);
    ASSERT_EQ(sync.add(s.device(t), r, e, j), Result::Accepted) << t;
    if (t > 5'000'000) {
      worst = std::max(worst, std::abs(static_cast<double>(e - t)));
      mean_naive += static_cast<double>(r - t);
      ++n;
    }
  }
  // Engine time of the sample within 50 us after 5 s, while the receive time
  // itself is 1.2 ms late on average (what stamping on arrival would give).
  RecordProperty("worst_mapping_error_us", std::to_string(worst));
  RecordProperty("mean_arrival_delay_us", std::to_string(mean_naive / n));
  RecordProperty("drift_error_ppm", std::to_string(sync.drift() * 1e6 + 80 / (1 + 80e-6)));
  EXPECT_LT(worst, 50.0);
  EXPECT_GT(mean_naive / n, 1000.0);
  EXPECT_NEAR(sync.drift(), -80e-6 / (1 + 80e-6), 5e-6) << "engine runs slow relative to this device";
}

TEST(ImuClockSync, ALateFrameIsDroppedNotTakenForAJump) {
  ImuClockSync sync;
  Stream s{0, 0.0};
  s.jitter_mean_us = 100;
  int64_t e = 0, j = 0;
  for (int64_t t = 0; t < 1'000'000; t += 10'000) sync.add(s.device(t), s.receive(t), e, j);
  EXPECT_EQ(sync.add(s.device(1'000'000), 1'000'000 + 45'000, e, j), Result::Suspect);
  EXPECT_EQ(sync.add(s.device(1'010'000), s.receive(1'010'000), e, j), Result::Late);
  EXPECT_EQ(sync.late(), 1u);
  EXPECT_EQ(sync.jumps(), 0u);
}

TEST(ImuClockSync, JumpIsConfirmedReportedAndRealigned) {
  for (const int64_t step : {int64_t{500'000}, int64_t{-2'000'000}}) {
    ImuClockSync sync;
    Stream s{1'000'000, -30e-6};
    int64_t e = 0, j = 0;
    for (int64_t t = 0; t < 8'000'000; t += 10'000) ASSERT_NE(sync.add(s.device(t), s.receive(t), e, j), Result::Jump);
    const double drift_before = sync.drift();
    s.offset_us += step;
    std::vector<Result> results;
    int64_t jump = 0;
    for (int64_t t = 8'000'000; t < 8'200'000; t += 10'000) {
      results.push_back(sync.add(s.device(t), s.receive(t), e, j));
      if (results.back() == Result::Jump) jump = j;
      if (results.size() > 3) {
        EXPECT_LT(std::abs(static_cast<double>(e - t)), 1500.0) << "re-aligned at " << t;
      }
    }
    EXPECT_THAT(results, ::testing::ElementsAreArray({Result::Suspect, Result::Suspect, Result::Jump, Result::Accepted,
                                                      Result::Accepted, Result::Accepted, Result::Accepted,
                                                      Result::Accepted, Result::Accepted, Result::Accepted,
                                                      Result::Accepted, Result::Accepted, Result::Accepted,
                                                      Result::Accepted, Result::Accepted, Result::Accepted,
                                                      Result::Accepted, Result::Accepted, Result::Accepted,
                                                      Result::Accepted}));
    EXPECT_NEAR(static_cast<double>(jump), static_cast<double>(step), 5000.0);
    EXPECT_EQ(sync.jumps(), 1u);
    EXPECT_DOUBLE_EQ(sync.drift(), drift_before) << "a jump keeps the oscillator's drift";
  }
}

TEST(ImuClockSync, RejectsBadConfigNamingTheField) {
  ImuClockSync::Config cfg;
  cfg.confirm_samples = 0;
  try {
    ImuClockSync bad(cfg);
    FAIL();
  } catch (const bws::Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("confirm_samples 0 must be 1..8"));
  }
}

}  // namespace
}  // namespace bws::devices
