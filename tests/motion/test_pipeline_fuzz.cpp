// Property test of the whole lift path: trajectory -> controller -> envelope,
// 10^6 ticks with random mode switches (all seven modes), random steps of β,
// r and the height offset, predictions that change shape, arrive late, are
// skipped or are refused, a load cell that drops out, reads NaN or leaves the
// harness-force band, and planned samples that are wild or NaN. Required:
// ZERO violations of position / speed / acceleration / jerk at the envelope
// output (relative tolerance 1e-9).
#include "envelope_checker.hpp"
#include "motion/bws_controller.hpp"
#include "prediction_fixture.hpp"
#include "motion_constants.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

namespace bws::motion {
namespace {

using test::kDt;

TEST(PipelineFuzz, MillionTicksOfModeBetaRatioChangesZeroViolations) {
  const DeviceConfig cfg;
  Rng rng(424242);
  SafetyEnvelope env(cfg, kDt);
  ControllerGains gains;
  gains.harness_stiffness_npm = 8000.0;
  BwsController ctl(gains, cfg.lift, kDt);
  LiftTrajectory traj(trajectory_config(cfg, gains.harness_stiffness_npm));
  const double z0 = 1.45;
  env.reset(MotionState{z0, 0.0, 0.0});
  ctl.reset(MotionState{z0, 0.0, 0.0});
  test::LimitChecker check(cfg.lift, kDt);
  check.start(env.lift_state());

  double t = 0.0, next_cycle = 0.0, pelvis_mean = 0.97;
  int cycle = 0;
  uint64_t refused_predictions = 0, mode_switches = 0, limited = 0, extrapolated = 0;
  bool dropout = false;
  const int ticks = 1'000'000;
  for (int k = 0; k < ticks; ++k) {
    t += kDt;
    // Session events.
    if (rng.uniform() < 1.0 / 2500) {
      ctl.set_mode(static_cast<LiftMode>(static_cast<int>(rng.uniform(0.0, 7.0))));
      ++mode_switches;
    }
    if (rng.uniform() < 1.0 / 1500) ctl.set_beta(rng.uniform(-0.2, 1.2));
    if (rng.uniform() < 1.0 / 1500) ctl.set_support_ratio(rng.uniform(0.0, 0.6));
    if (rng.uniform() < 1.0 / 5000) traj.set_height_offset(rng.uniform(-0.15, 0.15));
    if (rng.uniform() < 1.0 / 8000) pelvis_mean = rng.uniform(0.6, 1.2);  // subject sits down / stands
    if (rng.uniform() < 1.0 / 3000) dropout = !dropout;
    // Predictions at cycle ends: sometimes skipped (late), sometimes implausible.
    if (t >= next_cycle) {
      const double dur = rng.uniform(0.6, 2.5);
      if (rng.uniform() < 0.85) {
        auto p = test::make_prediction(cycle, dur, rng.uniform(1.5, 1.95), pelvis_mean / 1.75, rng.uniform(0.0, 0.03),
                                       rng.uniform(0.0, 6.28));
        if (rng.uniform() < 0.05) p.height_norm[static_cast<int>(rng.uniform(0.0, 100.0))] = std::nan("");
        try {
          traj.push(p, next_cycle + (rng.uniform() < 0.2 ? -0.1 : 0.0));
        } catch (const Error&) {
          ++refused_predictions;
        }
      }
      next_cycle += dur;
      ++cycle;
    }
    ControllerInput in;
    in.t_s = t;
    const MotionState& s = env.lift_state();
    const double force = std::max(8000.0 * (s.z - pelvis_mean - 0.45), 0.0) + rng.normal(0.0, 3.0);
    in.force_valid = !dropout;
    in.force_n = rng.uniform() < 0.001 ? std::numeric_limits<double>::quiet_NaN() : force;
    in.vcha = traj.sample(t);
    if (in.vcha.extrapolating) ++extrapolated;
    in.planned_valid = rng.uniform() < 0.99;
    in.planned = rng.uniform() < 0.001 ? LiftRequest{std::nan(""), 0.0, 0.0}
                                       : LiftRequest{rng.uniform(0.3, 1.9), rng.uniform(-1.0, 1.0), rng.uniform(-5.0, 5.0)};
    const ControllerOutput out = ctl.update(in);
    const LiftEnvelopeResult res = env.lift(out.desired, in.force_n, in.force_valid, true);
    ctl.commit(res);
    check.check(res.commanded, res.jerk_mps3);
    if (res.limited) ++limited;
  }
  EXPECT_EQ(check.violations(), 0u) << "first: " << check.first();
  EXPECT_EQ(check.ticks(), static_cast<uint64_t>(ticks));
  // The run really went through the cases it claims.
  EXPECT_GT(mode_switches, 300u);
  EXPECT_GT(refused_predictions, 10u);
  EXPECT_GT(extrapolated, 10000u);
  EXPECT_GT(limited, 10000u);
  std::cout << "[ figure ] pipeline fuzz: " << ticks << " ticks, " << check.violations() << " violations, "
            << mode_switches << " mode switches, " << refused_predictions << " refused predictions, " << extrapolated
            << " extrapolated ticks, " << limited << " limited ticks\n";
}

}  // namespace
}  // namespace bws::motion
