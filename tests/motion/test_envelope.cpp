// Safety envelope: tracking inside the limits, each limit acting and being
// reported, the harness-force band, NaN refusal, the treadmill.
#include "motion/safety_envelope.hpp"
#include "motion_constants.hpp"

#include "bws/lift_command_t.hpp"
#include "core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

namespace bws::motion {
namespace {

using ::testing::HasSubstr;
using test::kDt;
using test::kPi;

SafetyEnvelope make_envelope(double z0 = 1.1) {
  SafetyEnvelope env(DeviceConfig{}, kDt);
  env.reset(MotionState{z0, 0.0, 0.0});
  return env;
}

TEST(Envelope, TracksAFeasibleSinusoidWithoutLimiting) {
  // 3 cm at 1 Hz: 0.19 m/s, 1.2 m/s^2, 7.4 m/s^3, well inside the reference limits.
  SafetyEnvelope env = make_envelope(1.1);
  const double amp = 0.03, w = 2 * kPi;
  double worst = 0.0;
  int limited_ticks = 0;
  for (int k = 0; k < 5000; ++k) {
    const double t = (k + 1) * kDt;
    const LiftRequest r{1.1 + amp * std::sin(w * t), amp * w * std::cos(w * t), -amp * w * w * std::sin(w * t)};
    const auto out = env.lift(r, 300.0, true, true);
    if (out.limited != 0) ++limited_ticks;
    if (k > 1000) worst = std::max(worst, std::fabs(out.commanded.z - r.position_m));
  }
  // The start has a velocity step (request moves at 0.19 m/s at t=0), the jerk bound shapes it.
  EXPECT_LT(limited_ticks, 100);
  EXPECT_LT(worst, 2e-5);  // after the transient the feed-forward cascade follows to 20 um
}

TEST(Envelope, StepResponseIsJerkLimitedWithSmallOvershoot) {
  // 0.1 m step from rest: jerk-limited S-curve (speed 0.5, accel 3, jerk 60),
  // nested square-root tracking: overshoot below 1 % of the step.
  SafetyEnvelope env = make_envelope(1.0);
  double zmax = 0.0;
  int settled = -1;
  for (int k = 0; k < 3000; ++k) {
    const auto out = env.lift(LiftRequest{1.1, 0.0, 0.0}, 300.0, true, true);
    zmax = std::max(zmax, out.commanded.z);
    if (settled < 0 && std::fabs(out.commanded.z - 1.1) < 1e-4 && std::fabs(out.commanded.v) < 1e-3) settled = k;
  }
  EXPECT_LT(zmax - 1.1, 1e-3);
  EXPECT_GT(settled, 0);
  EXPECT_NEAR(env.lift_state().z, 1.1, 1e-9);
  std::cout << "[ figure ] envelope 0.1 m step: overshoot " << (zmax - 1.1) * 1e3 << " mm, within 0.1 mm after "
            << settled + 1 << " ms\n";
}

TEST(Envelope, StepBeyondTheTopStopsInsideTheRangeAndReportsIt) {
  const DeviceConfig cfg;
  SafetyEnvelope env = make_envelope(1.0);
  int32_t bits = 0;
  double zmax = 0.0, vmax = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const auto out = env.lift(LiftRequest{5.0, 0.0, 0.0}, 300.0, true, true);
    bits |= out.limited;
    zmax = std::max(zmax, out.commanded.z);
    vmax = std::max(vmax, out.commanded.v);
  }
  EXPECT_TRUE(bits & lift_command_t::LIMIT_POSITION);
  EXPECT_TRUE(bits & lift_command_t::LIMIT_SPEED);
  EXPECT_TRUE(bits & lift_command_t::LIMIT_JERK);
  EXPECT_LE(zmax, cfg.lift.position_max_m);
  EXPECT_LE(vmax, cfg.lift.speed_max_mps);
  EXPECT_NEAR(vmax, cfg.lift.speed_max_mps, 2e-4);  // cruises at the speed limit
  // Settles at the top of the range (request clipped to position_max_m less
  // two 0.1 mm margins, one inside the braking check).
  EXPECT_NEAR(env.lift_state().z, cfg.lift.position_max_m - 2e-4, 1e-9);
  EXPECT_NEAR(env.lift_state().v, 0.0, 1e-6);
}

TEST(Envelope, BrakesBeforeTheEndStopFromFullSpeed) {
  // Moving down at the speed limit 5 cm above the bottom: the stopping distance
  // (0.054 m at 0.5 m/s, see Braking tests) says braking must already be on.
  const DeviceConfig cfg;
  SafetyEnvelope env(cfg, kDt);
  env.reset(MotionState{cfg.lift.position_min_m + 0.06, -0.5, 0.0});
  double zmin = 10.0;
  int32_t bits = 0;
  for (int k = 0; k < 1000; ++k) {
    const auto out = env.lift(LiftRequest{0.0, -0.5, 0.0}, 300.0, true, true);
    zmin = std::min(zmin, out.commanded.z);
    bits |= out.limited;
  }
  EXPECT_GE(zmin, cfg.lift.position_min_m);
  EXPECT_TRUE(bits & lift_command_t::LIMIT_POSITION);
}

TEST(Envelope, AStateOutsideTheRangeIsBroughtBackWithinTheDynamicLimits) {
  // A drive homed wrongly or a narrowed range: the envelope starts 5 cm above
  // the top, still moving up. It cannot undo that, but it brakes and returns
  // without ever exceeding speed, acceleration or jerk.
  const DeviceConfig cfg;
  SafetyEnvelope env(cfg, kDt);
  env.reset(MotionState{cfg.lift.position_max_m + 0.05, 0.3, 0.0});
  MotionState prev = env.lift_state();
  int32_t bits = 0;
  for (int k = 0; k < 3000; ++k) {
    const auto out = env.lift(LiftRequest{2.0, 0.3, 0.0}, 300.0, true, true);
    bits |= out.limited;
    EXPECT_LE(std::fabs(out.commanded.v), cfg.lift.speed_max_mps + 1e-12);
    EXPECT_LE(std::fabs(out.commanded.a), cfg.lift.accel_max_mps2 + 1e-12);
    EXPECT_LE(std::fabs(out.commanded.a - prev.a) / kDt, cfg.lift.jerk_max_mps3 * (1 + 1e-9));
    prev = out.commanded;
  }
  EXPECT_TRUE(bits & lift_command_t::LIMIT_POSITION);
  EXPECT_LE(env.lift_state().z, cfg.lift.position_max_m);
  EXPECT_NEAR(env.lift_state().v, 0.0, 1e-6);
}

TEST(Envelope, RefusesNaNAndBrakesToRest) {
  SafetyEnvelope env(DeviceConfig{}, kDt);
  env.reset(MotionState{1.0, 0.3, 0.0});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto out = env.lift(LiftRequest{1.2, nan, 0.0}, 300.0, true, true);
  EXPECT_TRUE(out.refused);
  ASSERT_NE(out.refusal, nullptr);
  EXPECT_THAT(out.refusal, HasSubstr("velocity_mps"));
  EXPECT_TRUE(std::isfinite(out.commanded.z));
  out = env.lift(LiftRequest{nan, 0.0, 0.0}, 300.0, true, true);
  EXPECT_THAT(out.refusal, HasSubstr("position_m"));
  out = env.lift(LiftRequest{1.0, 0.0, std::numeric_limits<double>::infinity()}, 300.0, true, true);
  EXPECT_THAT(out.refusal, HasSubstr("acceleration_mps2"));
  for (int k = 0; k < 500; ++k) out = env.lift(LiftRequest{nan, nan, nan}, 300.0, true, true);
  EXPECT_EQ(env.refused_count(), 503u);
  EXPECT_NEAR(out.commanded.v, 0.0, 1e-9);  // braked to rest from 0.3 m/s
  EXPECT_NEAR(out.commanded.a, 0.0, 1e-9);
  // A valid request is followed again.
  for (int k = 0; k < 3000; ++k) out = env.lift(LiftRequest{1.05, 0.0, 0.0}, 300.0, true, true);
  EXPECT_FALSE(out.refused);
  EXPECT_NEAR(out.commanded.z, 1.05, 1e-6);
}

TEST(Envelope, ForceAboveMaximumAllowsNoUpwardMotion) {
  const DeviceConfig cfg;
  SafetyEnvelope env(cfg, kDt);
  env.reset(MotionState{1.0, 0.3, 1.0});  // moving up and accelerating
  const double over = cfg.harness.force_max_n + 50.0;
  double v_prev_extent = velocity_extent_up(env.lift_state(), cfg.lift.jerk_max_mps3);
  int32_t bits = 0;
  for (int k = 0; k < 2000; ++k) {
    const auto out = env.lift(LiftRequest{1.5, 0.4, 0.0}, over, true, true);
    bits |= out.limited;
    const double ext = velocity_extent_up(out.commanded, cfg.lift.jerk_max_mps3);
    EXPECT_LE(ext, std::max(v_prev_extent, 0.0) + 1e-9) << "tick " << k;  // never speeds up upward
    v_prev_extent = ext;
  }
  EXPECT_TRUE(bits & lift_command_t::LIMIT_FORCE);
  EXPECT_LE(env.lift_state().v, 1e-9);
  // A downward request is still followed (it lowers the force), and the lift
  // never comes back up while the force is high, even after the approach overshoot.
  for (int k = 0; k < 2000; ++k) {
    const auto out = env.lift(LiftRequest{0.9, 0.0, 0.0}, over, true, true);
    EXPECT_LE(out.commanded.v, 0.0) << "tick " << k;
  }
  EXPECT_NEAR(env.lift_state().z, 0.9, 2e-3);
}

TEST(Envelope, ForceBelowMinimumBlocksDownwardOnlyWithAPatient) {
  const DeviceConfig cfg;
  const double under = cfg.harness.force_min_n - 10.0;
  SafetyEnvelope env = make_envelope(1.2);
  double zmin = 10.0;
  int32_t bits = 0;
  for (int k = 0; k < 2000; ++k) {
    const auto out = env.lift(LiftRequest{1.0, 0.0, 0.0}, under, true, true);
    zmin = std::min(zmin, out.commanded.z);
    bits |= out.limited;
  }
  EXPECT_GE(zmin, 1.2 - 1e-12);
  EXPECT_TRUE(bits & lift_command_t::LIMIT_FORCE);
  // No patient: a low force is normal (empty harness), the lift may go down.
  for (int k = 0; k < 3000; ++k) env.lift(LiftRequest{1.0, 0.0, 0.0}, under, true, false);
  EXPECT_NEAR(env.lift_state().z, 1.0, 1e-5);
}

TEST(Envelope, TreadmillSpeedClippedAndAccelerationLimited) {
  const DeviceConfig cfg;
  SafetyEnvelope env = make_envelope();
  auto out = env.treadmill(5.0);
  EXPECT_TRUE(out.limited & lift_command_t::LIMIT_SPEED);
  EXPECT_TRUE(out.limited & lift_command_t::LIMIT_ACCEL);
  EXPECT_NEAR(out.speed_mps, cfg.treadmill.accel_max_mps2 * kDt, 1e-15);
  for (int k = 0; k < 10000; ++k) out = env.treadmill(5.0);
  EXPECT_DOUBLE_EQ(out.speed_mps, cfg.treadmill.speed_max_mps);  // 2 m/s after 4 s at 0.5 m/s^2
  out = env.treadmill(std::nan(""));
  EXPECT_TRUE(out.refused);
  EXPECT_THAT(out.refusal, HasSubstr("treadmill"));
  EXPECT_DOUBLE_EQ(out.speed_mps, cfg.treadmill.speed_max_mps);  // held
  for (int k = 0; k < 10000; ++k) out = env.treadmill(-1.0);
  EXPECT_DOUBLE_EQ(out.speed_mps, 0.0);  // never backwards
}

TEST(Envelope, RestrictionNarrowsTheLimitsAndRefusesToWidenThem) {
  const DeviceConfig cfg;
  SafetyEnvelope env = make_envelope(1.0);
  // Moving up at 0.4 m/s when the console asks for 0.2 m/s and a range ending
  // at 1.2 m, 5 cm above the lift.
  env.reset(MotionState{1.15, 0.4, 1.0});
  OperatingLimits narrow = env.operating_limits();
  narrow.position_max_m = 1.2;
  narrow.speed_max_mps = 0.2;
  narrow.treadmill_speed_max_mps = 1.0;
  env.restrict_limits(narrow);
  MotionState prev = env.lift_state();
  const double J = cfg.lift.jerk_max_mps3;
  double up_extent = velocity_extent_up(prev, J);
  for (int k = 0; k < 5000; ++k) {
    const auto out = env.lift(LiftRequest{1.5, 0.3, 0.0}, 300.0, true, true);
    const MotionState& s = out.commanded;
    // The device limits always hold.
    EXPECT_LE(std::fabs(s.a - prev.a) / kDt, J * (1 + 1e-9)) << k;
    EXPECT_LE(std::fabs(s.a), cfg.lift.accel_max_mps2 * (1 + 1e-12)) << k;
    EXPECT_LE(std::fabs(s.v), cfg.lift.speed_max_mps) << k;
    EXPECT_LE(s.z, cfg.lift.position_max_m) << k;
    // Too fast for the new limit: the upward velocity extent only shrinks.
    const double ext = velocity_extent_up(s, J);
    if (up_extent > narrow.speed_max_mps) {
      EXPECT_LE(ext, up_extent + 1e-9) << k;
    }
    up_extent = ext;
    prev = s;
  }
  // Inside the new range, at rest at its top.
  EXPECT_LE(env.lift_state().z, narrow.position_max_m);
  EXPECT_GT(env.lift_state().z, narrow.position_max_m - 1e-3);
  EXPECT_NEAR(env.lift_state().v, 0.0, 1e-9);
  for (int k = 0; k < 6000; ++k) env.treadmill(2.0);
  EXPECT_DOUBLE_EQ(env.treadmill_speed(), 1.0);
  // Asking for more than the device is refused, naming the field.
  OperatingLimits wide = narrow;
  wide.speed_max_mps = 0.8;
  try {
    env.restrict_limits(wide);
    FAIL() << "accepted a wider limit";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("speed_max_mps (0.800000) is above the device limit (0.500000)"));
  }
  wide = narrow;
  wide.position_min_m = 0.5;
  EXPECT_THROW(env.restrict_limits(wide), Error);
  EXPECT_DOUBLE_EQ(env.operating_limits().speed_max_mps, 0.2);  // a refused call changes nothing
  env.clear_restriction();
  EXPECT_DOUBLE_EQ(env.operating_limits().speed_max_mps, cfg.lift.speed_max_mps);
}

TEST(Envelope, RejectsBadConfiguration) {
  DeviceConfig cfg;
  EXPECT_THROW(
      {
        try {
          SafetyEnvelope env(cfg, 0.0);
        } catch (const Error& e) {
          EXPECT_THAT(e.what(), HasSubstr("period_s"));
          throw;
        }
      },
      Error);
  cfg.lift.position_max_m = 0.5;  // below position_min_m
  EXPECT_THROW(SafetyEnvelope(cfg, kDt), Error);
  EnvelopeTracking tr;
  tr.velocity_gain = -1.0;
  try {
    SafetyEnvelope env(DeviceConfig{}, kDt, tr);
    FAIL() << "accepted a negative gain";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("tracking.velocity_gain"));
  }
}

}  // namespace
}  // namespace bws::motion
