// Property test of the safety envelope: >= 10^6 ticks of random set-points
// (steps far outside the range, fast sinusoids, noise, NaN bursts), random
// harness-force episodes around both ends of the band and random patient
// attachment. Required: ZERO violations of position / speed / acceleration /
// jerk at the output (relative tolerance 1e-9), every output the exact
// integral of its jerk.
#include "envelope_checker.hpp"
#include "motion/safety_envelope.hpp"
#include "motion_constants.hpp"

#include "core/rng.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>

namespace bws::motion {
namespace {

using test::kDt;
using test::kPi;

struct RequestGenerator {
  explicit RequestGenerator(Rng& r, const LiftLimits& l) : rng(r), lim(l) {}

  void new_episode(const MotionState& now) {
    kind = static_cast<int>(rng.uniform(0.0, 5.0));
    left = static_cast<int>(rng.uniform(5.0, 2500.0));
    const double span = lim.position_max_m - lim.position_min_m;
    target = rng.uniform(lim.position_min_m - 0.3 * span, lim.position_max_m + 0.3 * span);
    amp = rng.uniform(0.0, 0.6);
    w = 2 * kPi * rng.uniform(0.05, 6.0);
    center = now.z;
    vjunk = rng.uniform(-2.0, 2.0);
    ajunk = rng.uniform(-10.0, 10.0);
    t = 0.0;
  }

  LiftRequest next(const MotionState& now) {
    if (left-- <= 0) new_episode(now);
    t += kDt;
    switch (kind) {
      case 0:  // step, sometimes with nonsense feed-forward
        return {target, rng.uniform() < 0.5 ? 0.0 : vjunk, rng.uniform() < 0.5 ? 0.0 : ajunk};
      case 1:  // sinusoid with consistent derivatives (often beyond the limits)
        return {center + amp * std::sin(w * t), amp * w * std::cos(w * t), -amp * w * w * std::sin(w * t)};
      case 2:  // noise around the current state
        return {now.z + rng.normal(0.0, 0.05), rng.normal(0.0, 0.5), rng.normal(0.0, 5.0)};
      case 3:  // a stream of requests with NaN now and then
        if (rng.uniform() < 0.2) return {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
        return {target, 0.0, 0.0};
      default:  // ramp at a random speed
        return {center + vjunk * t, vjunk, 0.0};
    }
  }

  Rng& rng;
  LiftLimits lim;
  int kind = 0, left = 0;
  double target = 1.0, amp = 0.0, w = 1.0, center = 1.0, vjunk = 0.0, ajunk = 0.0, t = 0.0;
};

TEST(EnvelopeFuzz, MillionRandomTicksZeroViolations) {
  DeviceConfig cfg;
  Rng rng(20261212);
  SafetyEnvelope env(cfg, kDt);
  env.reset(MotionState{1.1, 0.0, 0.0});
  test::LimitChecker check(cfg.lift, kDt);
  check.start(env.lift_state());
  RequestGenerator gen(rng, cfg.lift);
  gen.new_episode(env.lift_state());

  double force = 300.0;
  bool attached = true;
  int force_left = 0;
  uint64_t limited_ticks = 0, force_ticks = 0;
  const int ticks = 1'000'000;
  for (int k = 0; k < ticks; ++k) {
    if (force_left-- <= 0) {
      force_left = static_cast<int>(rng.uniform(10.0, 3000.0));
      const double u = rng.uniform();
      force = u < 0.25 ? rng.uniform(cfg.harness.force_max_n, 1000.0)
                       : (u < 0.5 ? rng.uniform(-50.0, cfg.harness.force_min_n) : rng.uniform(50.0, 550.0));
      attached = rng.uniform() < 0.7;
    }
    const auto out = env.lift(gen.next(env.lift_state()), force, rng.uniform() > 0.01, attached);
    check.check(out.commanded, out.jerk_mps3);
    if (out.limited) ++limited_ticks;
    if (out.limited & 16) ++force_ticks;
  }
  EXPECT_EQ(check.violations(), 0u) << "first: " << check.first();
  EXPECT_EQ(check.ticks(), static_cast<uint64_t>(ticks));
  // The limits were really exercised, not avoided.
  EXPECT_GT(limited_ticks, static_cast<uint64_t>(ticks / 10));
  EXPECT_GT(force_ticks, 1000u);
  EXPECT_GT(env.refused_count(), 1000u);
  std::cout << "[ figure ] envelope fuzz: " << ticks << " ticks, " << check.violations() << " violations, "
            << limited_ticks << " ticks limited, " << force_ticks << " force-band ticks, " << env.refused_count()
            << " refused\n";
}

TEST(EnvelopeFuzz, RandomRestrictionsNeverBreakTheDeviceLimits) {
  // The console narrows and widens (back to the device) the range and speed
  // at random moments, often with the lift outside the new limits; the
  // device limits must hold at every tick regardless.
  DeviceConfig cfg;
  Rng rng(99);
  SafetyEnvelope env(cfg, kDt);
  env.reset(MotionState{1.1, 0.0, 0.0});
  test::LimitChecker check(cfg.lift, kDt);
  check.start(env.lift_state());
  RequestGenerator gen(rng, cfg.lift);
  gen.new_episode(env.lift_state());
  int restrictions = 0, next_change = 0;
  for (int k = 0; k < 300000; ++k) {
    if (k >= next_change) {
      next_change = k + static_cast<int>(rng.uniform(200.0, 5000.0));
      if (rng.uniform() < 0.3) {
        env.clear_restriction();
      } else {
        OperatingLimits o;
        o.position_min_m = rng.uniform(cfg.lift.position_min_m, 1.0);
        o.position_max_m = rng.uniform(o.position_min_m + 0.01, cfg.lift.position_max_m);
        o.speed_max_mps = rng.uniform(0.01, cfg.lift.speed_max_mps);
        o.treadmill_speed_max_mps = cfg.treadmill.speed_max_mps;
        o.treadmill_accel_max_mps2 = cfg.treadmill.accel_max_mps2;
        env.restrict_limits(o);
        ++restrictions;
      }
    }
    const auto out = env.lift(gen.next(env.lift_state()), 300.0, true, true);
    check.check(out.commanded, out.jerk_mps3);
  }
  EXPECT_EQ(check.violations(), 0u) << "first: " << check.first();
  EXPECT_GT(restrictions, 50);
}

TEST(EnvelopeFuzz, RandomLimitSetsZeroViolations) {
  // Other devices: narrow ranges, slow or fast drives, coarse and fine periods.
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    DeviceConfig cfg;
    cfg.lift.position_min_m = rng.uniform(0.5, 0.9);
    cfg.lift.position_max_m = cfg.lift.position_min_m + rng.uniform(0.05, 1.0);
    cfg.lift.park_position_m = 0.5 * (cfg.lift.position_min_m + cfg.lift.position_max_m);
    cfg.lift.speed_max_mps = rng.uniform(0.05, 1.0);
    cfg.lift.accel_max_mps2 = rng.uniform(0.5, 8.0);
    cfg.lift.jerk_max_mps3 = rng.uniform(5.0, 200.0);
    const double dt = trial % 2 ? 0.001 : 0.004;
    SafetyEnvelope env(cfg, dt);
    test::LimitChecker check(cfg.lift, dt);
    check.start(env.lift_state());
    RequestGenerator gen(rng, cfg.lift);
    gen.new_episode(env.lift_state());
    for (int k = 0; k < 20000; ++k) {
      const auto out = env.lift(gen.next(env.lift_state()), 300.0, true, true);
      check.check(out.commanded, out.jerk_mps3);
    }
    EXPECT_EQ(check.violations(), 0u) << "trial " << trial << " first: " << check.first();
  }
}

}  // namespace
}  // namespace bws::motion
