// The belt request the session steps at its sample rate reaches the drive
// as a ramp (LiftLoopConfig::belt_request_period_s): a scripted 0.2 m/s^2
// ramp, sent as a 100 Hz staircase, is commanded at 0.2 m/s^2 and never
// limited by the envelope (it used to be limited, and reported so on
// BWS_SAFETY, 4 ticks in every 10); a real step is still limited at the
// device's acceleration and reported; a hold ramps the belt down at the limit.
#include "support/loop_rig.hpp"

#include "bws/channels.hpp"
#include "core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace bws::session {
namespace {

struct BeltSeen {
  std::vector<treadmill_t> treadmill;  // BWS_TREADMILL, 100 Hz
  int limiting_reports = 0;            // ClipRecords with the treadmill limited
};

std::function<void(const control::MessageRing::View&)> collect(BeltSeen& seen) {
  return [&seen](const control::MessageRing::View& v) {
    if (v.is_record() && v.record_kind() == kClipRecord) {
      if (v.record<ClipRecord>().treadmill_limited != 0) ++seen.limiting_reports;
    } else if (v.channel == channel_of<treadmill_t>::index) {
      treadmill_t t;
      ASSERT_EQ(t.decode(v.data, 0, v.size), v.size);
      seen.treadmill.push_back(t);
    }
  };
}

TEST(BeltDemand, AStaircaseRampReachesTheDriveAsTheRampItIsWithoutLimiting) {
  test::LoopRig r;
  LiftDemand d;
  d.support_ratio = 0.2;
  r.start(d);
  r.run(500);  // settle at 0 m/s
  BeltSeen seen;
  const double ramp = 0.2;  // m/s^2, below the reference device's 0.5
  for (int k = 1; k <= 300; ++k) {  // 3 s: 0 -> 0.6 m/s in 100 Hz steps
    d.treadmill_mps = ramp * 0.01 * k;
    r.loop.request(d);
    r.run(10, collect(seen));
  }
  EXPECT_EQ(seen.limiting_reports, 0);
  ASSERT_GT(seen.treadmill.size(), 250u);
  // After the first request period the command rises at the ramp's rate (to
  // 1e-9: the slew is the request step over its period).
  for (size_t i = 2; i < seen.treadmill.size(); ++i)
    EXPECT_NEAR(seen.treadmill[i].commanded_accel_mps2, ramp, 1e-9) << "message " << i;
  EXPECT_NEAR(seen.treadmill.back().commanded_speed_mps, 0.6, 0.002 + 1e-12);
}

TEST(BeltDemand, ARealStepIsStillLimitedAtTheDevicesAccelerationAndReported) {
  test::LoopRig r;
  LiftDemand d;
  d.support_ratio = 0.2;
  r.start(d);
  r.run(500);
  BeltSeen seen;
  d.treadmill_mps = 1.0;  // at once
  r.loop.request(d);
  r.run(3000, collect(seen));
  const double limit = r.setup.device.treadmill.accel_max_mps2;
  EXPECT_GE(seen.limiting_reports, 1);
  ASSERT_GT(seen.treadmill.size(), 100u);
  EXPECT_NEAR(seen.treadmill[50].commanded_accel_mps2, limit, 1e-9);  // 0.5 s in: at the limit
  EXPECT_NEAR(seen.treadmill.back().commanded_speed_mps, 1.0, 1e-12);  // reached after 2 s
}

TEST(BeltDemand, AHoldRampsTheBeltDownAtTheLimitAndAResumeRampsBackFromThere) {
  test::LoopRig r;
  LiftDemand d;
  d.support_ratio = 0.2;
  d.treadmill_mps = 0.8;
  r.start(d);
  r.run(3000);  // at speed
  BeltSeen down;
  r.loop.operator_pause();
  r.run(1000, collect(down));
  const double limit = r.setup.device.treadmill.accel_max_mps2;
  ASSERT_GT(down.treadmill.size(), 50u);
  EXPECT_NEAR(down.treadmill[20].commanded_accel_mps2, -limit, 1e-9);
  const double at_resume = down.treadmill.back().commanded_speed_mps;
  EXPECT_NEAR(at_resume, 0.8 - limit * 1.0, 0.011);
  BeltSeen up;
  r.loop.operator_resume();
  r.run(1000, collect(up));
  ASSERT_GT(up.treadmill.size(), 50u);
  // From where the belt was, toward the unchanged request at the limit: no jump.
  EXPECT_NEAR(up.treadmill.front().commanded_speed_mps, at_resume, limit * 0.011);
  EXPECT_NEAR(up.treadmill[20].commanded_accel_mps2, limit, 1e-9);
}

TEST(BeltDemand, ARequestPeriodShorterThanAControlPeriodIsRefused) {
  test::LoopRig r;
  LiftLoopConfig c = test::LoopRig::config_for(r.setup);
  c.belt_request_period_s = 0.0;
  try {
    LiftLoop bad(c, r.rig.lift(), r.rig.load_cell(), r.rig.treadmill(), r.ring);
    FAIL() << "a zero belt request period was taken";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "lift loop: belt request period 0.000000 s must be at least one control period (0.001000 s)");
  }
}

}  // namespace
}  // namespace bws::session
