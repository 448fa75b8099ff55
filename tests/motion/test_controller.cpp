// The BWS controller in closed loop with a test-local lift + harness model:
// constant BWS regulates r m g, VCHA tracks the trajectory, blend / ratio /
// mode changes are bumpless, anti-windup at β = 1, hold and quick stop.
#include "motion/bws_controller.hpp"
#include "motion_constants.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"
#include "prediction_fixture.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <utility>
#include <vector>

namespace bws::motion {
namespace test {

// ---- test-local plant (the real simulated plant lives in hardware/sim) -------
// An ideal cyclic-synchronous-position lift drive with one tick of transport
// delay, a harness spring that goes slack below its rest length, the pelvis
// moving with the double-bump vertical CoM motion of walking, and a noisy load
// cell (seeded).
struct PlantParams {
  double stiffness_npm = 10000.0;  // harness k
  double rest_length_m = 0.45;
  double pelvis_mean_m = 0.97;     // pelvis height, standing in the harness
  double pelvis_amp_m = 0.01;      // vertical excursion (two bumps per cycle)
  double cycle_s = 1.1;
  double noise_n = 2.0;            // load-cell noise sd
};

class LiftPlant {
 public:
  LiftPlant(const PlantParams& p, Rng& rng) : p_(p), rng_(rng) {}

  double pelvis(double t) const {
    return p_.pelvis_mean_m + p_.pelvis_amp_m * std::cos(4.0 * 3.14159265358979323846 * t / p_.cycle_s);
  }
  // The drive reaches last tick's command (CSP with one period of delay).
  void command(double z) {
    lift_ = pending_;
    pending_ = z;
  }
  void place(double z) { lift_ = pending_ = z; }
  double lift() const { return lift_; }
  double true_force(double t) const { return p_.stiffness_npm * std::max(lift_ - pelvis(t) - p_.rest_length_m, 0.0); }
  double measured_force(double t) { return true_force(t) + rng_.normal(0.0, p_.noise_n); }
  const PlantParams& params() const { return p_; }

 private:
  PlantParams p_;
  Rng& rng_;
  double lift_ = 1.45, pending_ = 1.45;
};

}  // namespace test

namespace {

using ::testing::HasSubstr;
using test::kDt;
constexpr double kG = 9.81;

// One closed loop: trajectory -> controller -> envelope -> plant.
struct Loop {
  explicit Loop(const test::PlantParams& pp = {}, uint64_t seed = 1, double slack_guard_n = -1.0)
      : rng(seed),
        plant(pp, rng),
        env(DeviceConfig{}, kDt),
        traj(trajectory_config(DeviceConfig{}, pp.stiffness_npm)),
        ctl(gains_for(pp, slack_guard_n), DeviceConfig{}.lift, kDt) {
    // Start with the harness at pretension over the standing pelvis.
    const double z0 = pp.pelvis_mean_m + pp.rest_length_m + 40.0 / pp.stiffness_npm;
    plant.place(z0);
    env.reset(MotionState{z0, 0.0, 0.0});
    ctl.reset(MotionState{z0, 0.0, 0.0});
  }
  // slack_guard_n < 0: the default guard.
  static ControllerGains gains_for(const test::PlantParams& pp, double slack_guard_n = -1.0) {
    ControllerGains g = admittance_for(pp.stiffness_npm);
    if (slack_guard_n >= 0.0) g.slack_guard_n = slack_guard_n;
    return g;
  }
  // Predictions that match the plant's pelvis exactly (a perfect estimator).
  void predict_cycles_until(double t_end) {
    const PlantParams_ pp{plant.params()};
    while (next_cycle_s < t_end) {
      auto p = test::make_prediction(cycle, pp.p.cycle_s, 1.75, pp.p.pelvis_mean_m / 1.75, pp.p.pelvis_amp_m / 1.75);
      traj.push(p, next_cycle_s);
      next_cycle_s += pp.p.cycle_s;
      ++cycle;
    }
  }
  struct PlantParams_ {
    test::PlantParams p;
  };
  void step() {
    t += kDt;
    ControllerInput in;
    in.t_s = t;
    force = plant.measured_force(t);
    in.force_n = force;
    in.force_valid = true;
    in.vcha = traj.sample(t);
    out = ctl.update(in);
    res = env.lift(out.desired, force, true, true);
    ctl.commit(res);
    plant.command(res.commanded.z);
  }

  Rng rng;
  test::LiftPlant plant;
  SafetyEnvelope env;
  LiftTrajectory traj;
  BwsController ctl;
  double t = 0.0, force = 0.0, next_cycle_s = 0.0;
  int cycle = 0;
  ControllerOutput out;
  LiftEnvelopeResult res;
};

double rms(const std::vector<double>& e) {
  double s = 0;
  for (double x : e) s += x * x;
  return std::sqrt(s / static_cast<double>(e.size()));
}

// Runs constant BWS at r = 0.4 for 20 s; returns the mean and RMS of the true
// force error over the last 10 s.
struct ForceFigures {
  double mean, rms, jerk_limited_share;
};
ForceFigures constant_bws_error(double stiffness_npm) {
  test::PlantParams pp;
  pp.stiffness_npm = stiffness_npm;
  Loop loop(pp);
  loop.ctl.set_support_ratio(0.4);
  loop.ctl.set_mode(LiftMode::ConstantForce);
  const double target = 0.4 * 75.0 * kG;  // 294.3 N
  std::vector<double> err;
  double mean = 0;
  int jerk_limited = 0;
  for (int k = 0; k < 20000; ++k) {
    loop.step();
    EXPECT_EQ(loop.out.beta, 0.0);
    if (k >= 10000) {
      err.push_back(loop.plant.true_force(loop.t) - target);
      mean += err.back();
      if (loop.res.limited & lift_command_t::LIMIT_JERK) ++jerk_limited;
    }
  }
  EXPECT_NEAR(loop.out.force_target_n, target, 1e-9);
  const double n = static_cast<double>(err.size());
  return {mean / n, rms(err), jerk_limited / n};
}

TEST(Controller, ConstantBwsRegulatesTheSupportForce) {
  // Over the harness range the brief names. The passive harness (lift held)
  // sees k * 1 cm of force amplitude from the pelvis (RMS k * 1 cm / sqrt 2);
  // the admittance loop designed for w_n = 55 rad/s, zeta = 0.8 (defaults) has
  // |S| below 0.6 at the 11.4 rad/s double bump, whatever k is.
  for (double k : {5000.0, 10000.0, 20000.0}) {
    const ForceFigures f = constant_bws_error(k);
    const double passive = k * 0.01 / std::sqrt(2.0);
    EXPECT_LT(std::fabs(f.mean), 3.0) << "k=" << k;  // mean force error [N]
    EXPECT_LT(f.rms, 0.6 * passive) << "k=" << k;
    // Load-cell noise (2 N) must not keep the jerk limit busy.
    EXPECT_LT(f.jerk_limited_share, 0.05) << "k=" << k;
    std::cout << "[ figure ] constant BWS r=0.4, k=" << k / 1000 << " kN/m, pelvis +-1 cm double bump: mean force error "
              << f.mean << " N, RMS " << f.rms << " N (passive harness " << passive << " N), jerk-limited ticks "
              << 100 * f.jerk_limited_share << " %\n";
  }
}

// Constant BWS at r = 0.4 with predictions pushed ahead of the plant: the
// pelvis as predicted times amp_scale, late by lag_s. Returns the RMS of the
// true force error over the last 10 s of 20 and its mean.
ForceFigures constant_bws_with_predictions(double feedforward, double amp_scale, double lag_s) {
  test::PlantParams pp;
  ControllerGains g = Loop::gains_for(pp);
  g.prediction_feedforward = feedforward;
  Loop loop(pp);
  loop.ctl.set_gains(g);
  loop.ctl.set_support_ratio(0.4);
  loop.ctl.set_mode(LiftMode::ConstantForce);
  const double target = 0.4 * 75.0 * kG;
  std::vector<double> err;
  double mean = 0;
  int jerk_limited = 0;
  double next = lag_s;
  int cycle = 0;
  for (int k = 0; k < 20000; ++k) {
    while (next < loop.t + 0.5) {
      loop.traj.push(test::make_prediction(cycle++, pp.cycle_s, 1.75, pp.pelvis_mean_m / 1.75,
                                           amp_scale * pp.pelvis_amp_m / 1.75),
                     next);
      next += pp.cycle_s;
    }
    loop.step();
    if (k >= 10000) {
      err.push_back(loop.plant.true_force(loop.t) - target);
      mean += err.back();
      if (loop.res.limited & lift_command_t::LIMIT_JERK) ++jerk_limited;
    }
  }
  const double n = static_cast<double>(err.size());
  return {mean / n, rms(err), jerk_limited / n};
}

TEST(Controller, ThePredictionFeedForwardLeavesTheForceLoopOnlyThePredictionsError) {
  // Without it (gamma = 0, the classic constant BWS) the admittance errs by
  // about D * pelvis velocity; moving with the predicted CoM velocity leaves
  // the loop the prediction's error. The request carries the predicted
  // velocity but not its acceleration (which made the reference plant's force
  // worse: docs/motion.md), so the envelope's tracking and the back-calculation
  // take off part of it: a perfect prediction leaves 0.55 of the error, one 20 %
  // short and 40 ms late 0.84 (measured); the mean force stays on target.
  const ForceFigures none = constant_bws_with_predictions(0.0, 1.0, 0.0);
  const ForceFigures perfect = constant_bws_with_predictions(1.0, 1.0, 0.0);
  const ForceFigures off = constant_bws_with_predictions(1.0, 0.8, 0.04);
  EXPECT_GT(none.rms, 20.0);  // the classic loop's ripple is there to remove (measured 24 N)
  EXPECT_LT(perfect.rms, 0.65 * none.rms);
  EXPECT_LT(off.rms, 0.92 * none.rms);
  EXPECT_LT(perfect.rms, off.rms);
  for (const ForceFigures* f : {&none, &perfect, &off}) {
    EXPECT_LT(std::fabs(f->mean), 3.0);
    EXPECT_LT(f->jerk_limited_share, 0.05);
  }
  std::cout << "[ figure ] constant BWS r=0.4, k=10 kN/m, pelvis +-1 cm: RMS force error " << none.rms
            << " N without the prediction feed-forward, " << perfect.rms << " N with a perfect prediction, "
            << off.rms << " N with one 20 % short and 40 ms late\n";
}

TEST(Controller, ThePredictionFeedForwardFadesOutWhenNoNewCycleComes) {
  // Two controllers, the same force; one sees a trajectory moving at 5 cm/s,
  // the other a still one (each run 0.3 s, past the trust ramp). Inside the predicted cycle, and up to 0.25 s past
  // it, the moving one's request moves with it; from 0.75 s past, nothing is
  // left of it (the subject stopped: a repeated last cycle must not rock the
  // lift).
  auto request_velocity = [](double v, double extrapolated_s, bool allowed = true) {
    BwsController c(ControllerGains{}, DeviceConfig{}.lift, kDt);
    c.reset(MotionState{1.45, 0.0, 0.0}, 0.2);
    c.set_mode(LiftMode::ConstantForce);
    ControllerInput in;
    in.force_n = 0.2 * 75.0 * kG;
    in.force_valid = true;
    in.vcha.valid = true;
    in.vcha.z = 1.45;
    in.vcha.v = v;
    in.vcha.extrapolating = extrapolated_s > 0.0;
    in.vcha.extrapolated_s = extrapolated_s;
    in.feedforward_allowed = allowed;
    ControllerOutput out;
    // Past the trust ramp (kFeedforwardTrustRamp_s): the feed-forward starts
    // from nothing after a reset.
    for (int k = 1; k <= 300; ++k) {
      in.t_s = k * kDt;
      out = c.update(in);
      LiftEnvelopeResult r;
      r.commanded = MotionState{out.desired.position_m, out.desired.velocity_mps, 0.0};
      c.commit(r);
    }
    return out.desired.velocity_mps;
  };
  for (double past : {0.0, 0.2, 0.25}) EXPECT_NEAR(request_velocity(0.05, past) - request_velocity(0.0, past), 0.05, 1e-3) << past;
  const double half = request_velocity(0.05, 0.5) - request_velocity(0.0, 0.5);
  EXPECT_NEAR(half, 0.025, 1e-3);  // the C2 fade's midpoint
  for (double past : {0.75, 2.0}) EXPECT_EQ(request_velocity(0.05, past), request_velocity(0.0, past)) << past;
  // Outside the normal state the session does not allow it: nothing of it.
  EXPECT_EQ(request_velocity(0.05, 0.0, false), request_velocity(0.0, 0.0, false));
}

// VCHA with a perfect prediction, on its own (guard off) and with the slack
// guard: the lift follows the pelvis, so the harness force is flat, at the
// pretension without the guard and at the guard's force with it.
struct VchaRun {
  double track_rms_m, fmin, fmax, beta;
};
VchaRun run_vcha(double slack_guard_n) {
  Loop loop({}, 1, slack_guard_n);
  loop.ctl.set_support_ratio(0.2);
  loop.ctl.set_mode(LiftMode::Vcha);
  std::vector<double> track;
  double fmin = 1e9, fmax = -1e9;
  for (int k = 0; k < 12000; ++k) {
    loop.predict_cycles_until(loop.t + 0.5);
    loop.step();
    if (k >= 6000) {  // beta has ramped to 1 after 2 s
      track.push_back(loop.res.commanded.z - loop.out.desired.position_m);
      const double f = loop.plant.true_force(loop.t);
      fmin = std::min(fmin, f), fmax = std::max(fmax, f);
    }
  }
  return {rms(track), fmin, fmax, loop.out.beta};
}

TEST(Controller, VchaTracksTheTrajectoryAndKeepsThePretension) {
  const VchaRun r = run_vcha(0.0);
  EXPECT_DOUBLE_EQ(r.beta, 1.0);
  EXPECT_LT(r.track_rms_m, 1e-4);  // envelope output follows the VCHA set-point to 0.1 mm
  // The harness keeps about its pretension (40 N); one tick of drive delay
  // costs k * v * dt ~ 1.1 N.
  EXPECT_GT(r.fmin, 30.0);
  EXPECT_LT(r.fmax, 50.0);
  std::cout << "[ figure ] VCHA beta=1, no guard: envelope vs set-point RMS " << r.track_rms_m * 1e3
            << " mm, harness force " << r.fmin << ".." << r.fmax << " N (pretension 40 N)\n";
}

TEST(Controller, VchaSlackGuardHoldsTheHarnessAtItsForce) {
  const double guard = ControllerGains{}.slack_guard_n;
  ASSERT_GT(guard, 40.0);  // above the pretension, or this test shows nothing
  const VchaRun r = run_vcha(guard);
  EXPECT_DOUBLE_EQ(r.beta, 1.0);
  // The guard's path lies above the trajectory; it takes over and regulates
  // the force to the guard within the force loop's ripple (measured ±5.2 N, allowed 8 N).
  EXPECT_GT(r.fmin, guard - 8.0);
  EXPECT_LT(r.fmax, guard + 8.0);
  std::cout << "[ figure ] VCHA beta=1, slack guard " << guard << " N: harness force " << r.fmin << ".." << r.fmax
            << " N\n";
}

TEST(Controller, BetaAndRatioStepsAreBumpless) {
  Loop loop;
  loop.ctl.set_support_ratio(0.2);
  loop.ctl.set_beta(0.0);
  loop.ctl.set_mode(LiftMode::Blend);
  double max_step = 0, max_speed = 0, gap_at_switch = 0;
  int32_t bits = 0;
  double prev = loop.out.desired.position_m;
  for (int k = 0; k < 16000; ++k) {
    loop.predict_cycles_until(loop.t + 0.5);
    if (k == 3000) {
      gap_at_switch = std::fabs(loop.traj.sample(loop.t).z - loop.ctl.admittance_position());
      loop.ctl.set_beta(0.6);  // steps of the targets
    }
    if (k == 6000) loop.ctl.set_support_ratio(0.4);
    if (k == 9000) loop.ctl.set_beta(1.0);
    if (k == 12000) {
      loop.ctl.set_beta(0.3);
      loop.ctl.set_support_ratio(0.2);
    }
    loop.step();
    if (k > 0) max_step = std::max(max_step, std::fabs(loop.out.desired.position_m - prev));
    max_speed = std::max(max_speed, std::fabs(loop.out.desired.velocity_mps));
    prev = loop.out.desired.position_m;
    if (k > 10) bits |= loop.res.limited;
  }
  // At 0.2 body weight the harness stretches ~1 cm more than the VCHA
  // set-point assumes: a raw step of beta by 0.6 would jump the reference by > 5 mm.
  EXPECT_GT(gap_at_switch, 0.009);
  EXPECT_LT(max_step, 3e-4);   // < 0.3 mm per 1 ms tick
  EXPECT_LT(max_speed, 0.3);   // [m/s], inside the 0.5 m/s limit
  // The envelope never had to clip position, speed or acceleration.
  EXPECT_EQ(bits & (lift_command_t::LIMIT_POSITION | lift_command_t::LIMIT_SPEED | lift_command_t::LIMIT_ACCEL), 0);
  EXPECT_NEAR(loop.out.beta, 0.3, 1e-12);
  EXPECT_NEAR(loop.out.support_ratio, 0.2, 1e-12);
  std::cout << "[ figure ] beta/r steps: max reference step " << max_step * 1e3 << " mm/tick, max reference speed "
            << max_speed << " m/s, gap at the beta step " << gap_at_switch * 1e3 << " mm\n";
}

TEST(Controller, NoWindupWhileBetaIsOneThenBumplessFallbackToForceControl) {
  Loop loop;
  loop.ctl.set_support_ratio(0.4);  // 294 N wanted, VCHA gives ~40 N: a large force error
  loop.ctl.set_mode(LiftMode::Vcha);
  for (int k = 0; k < 12000; ++k) {
    loop.predict_cycles_until(loop.t + 0.5);
    loop.step();
  }
  // The admittance state followed the lift instead of integrating 250 N of error.
  EXPECT_LT(std::fabs(loop.ctl.admittance_position() - loop.res.commanded.z), 2e-3);
  // Degrade: fall back to constant BWS.
  loop.ctl.set_mode(LiftMode::ConstantForce);
  double prev = loop.out.desired.position_m, max_step = 0;
  std::vector<double> f;
  for (int k = 0; k < 8000; ++k) {
    loop.predict_cycles_until(loop.t + 0.5);
    loop.step();
    max_step = std::max(max_step, std::fabs(loop.out.desired.position_m - prev));
    prev = loop.out.desired.position_m;
    if (k >= 6000) f.push_back(loop.plant.true_force(loop.t));
  }
  EXPECT_LT(max_step, 3e-4);
  double mean = 0;
  for (double x : f) mean += x;
  mean /= static_cast<double>(f.size());
  EXPECT_NEAR(mean, 0.4 * 75 * kG, 5.0);
}

TEST(Controller, EnvelopeClippingDoesNotWindUpTheAdmittance) {
  // A tall subject: 0.4 body weight needs the lift at 1.619 m, above the 1.6 m
  // end of the range, so the envelope holds it at the top for 5 s.
  test::PlantParams pp;
  pp.pelvis_mean_m = 1.14;
  pp.pelvis_amp_m = 0.0;
  Loop loop(pp);
  loop.ctl.set_support_ratio(0.4);
  loop.ctl.set_mode(LiftMode::ConstantForce);
  double max_gap = 0.0;
  int32_t bits = 0;
  for (int k = 0; k < 5000; ++k) {
    loop.step();
    bits |= loop.res.limited;
    max_gap = std::max(max_gap, loop.out.desired.position_m - loop.res.commanded.z);
  }
  EXPECT_TRUE(bits & lift_command_t::LIMIT_POSITION);
  // Back-calculation keeps the reference within 2.5 cm of the lift (the gap
  // grows with the admittance bandwidth: 1 cm at 35 rad/s, 2 cm at 70 rad/s;
  // without it the admittance integrates ~0.5 m/s of force error away).
  EXPECT_LT(max_gap, 0.025);
  // A reachable target (1.594 m) is then regulated at once, no unwinding first.
  loop.ctl.set_support_ratio(0.05);
  for (int k = 0; k < 3000; ++k) loop.step();
  EXPECT_NEAR(loop.plant.true_force(loop.t), 0.05 * 75 * kG, 3.0);
}

TEST(Controller, HoldAndQuickStopBrakeWithBoundedJerkAndHold) {
  for (LiftMode stop : {LiftMode::Hold, LiftMode::QuickStop}) {
    Loop loop;
    loop.ctl.set_mode(LiftMode::Planned);
    ControllerInput in;
    // Drive a planned ramp at 0.3 m/s, then stop.
    loop.env.reset(MotionState{1.0, 0.3, 0.0});
    loop.ctl.reset(MotionState{1.0, 0.3, 0.0});
    loop.ctl.set_mode(stop);
    const DeviceConfig device;  // quick stop brakes at the device's limits, hold at the controller's gentler ones
    const ControllerGains gains;
    const double A = stop == LiftMode::Hold ? gains.hold_accel_mps2 : device.lift.accel_max_mps2;
    const double J = stop == LiftMode::Hold ? gains.hold_jerk_mps3 : device.lift.jerk_max_mps3;
    double prev_a = 0.3 * 0, prev_v = 0.3;
    int stopped_at = -1;
    for (int k = 0; k < 2000; ++k) {
      in.t_s = (k + 1) * kDt;
      const auto out = loop.ctl.update(in);
      const auto res = loop.env.lift(out.desired, 300.0, true, true);
      loop.ctl.commit(res);
      EXPECT_LE(std::fabs(out.desired.acceleration_mps2 - prev_a) / kDt, J * (1 + 1e-9) + 1e-9);
      EXPECT_LE(std::fabs(out.desired.acceleration_mps2), A + 1e-12);
      EXPECT_LE(out.desired.velocity_mps, prev_v + 1e-12);  // only ever slows down
      prev_a = out.desired.acceleration_mps2;
      prev_v = out.desired.velocity_mps;
      if (stopped_at < 0 && out.desired.velocity_mps == 0.0) stopped_at = k;
    }
    // Time-optimal under (A, J): v/A + A/J when the peak A is reached (v >= A^2/J),
    // else the triangular 2 sqrt(v/J).
    const double v0 = 0.3;
    const double expected = v0 >= A * A / J ? v0 / A + A / J : 2.0 * std::sqrt(v0 / J);
    EXPECT_NEAR(stopped_at * kDt, expected, 2e-3) << lift_mode_name(stop);
    EXPECT_NEAR(loop.env.lift_state().v, 0.0, 1e-9);
    const double z_hold = loop.env.lift_state().z;
    for (int k = 0; k < 100; ++k) {
      in.t_s += kDt;
      loop.ctl.commit(loop.env.lift(loop.ctl.update(in).desired, 300.0, true, true));
    }
    EXPECT_NEAR(loop.env.lift_state().z, z_hold, 1e-9);
  }
}

TEST(Controller, PlannedModeFollowsThePlanSampleDirectly) {
  Loop loop;
  loop.ctl.set_mode(LiftMode::Planned);
  ControllerInput in;
  in.t_s = 0.001;
  in.planned = LiftRequest{1.3, 0.1, 0.2};
  in.planned_valid = true;
  const auto out = loop.ctl.update(in);
  EXPECT_EQ(out.desired.position_m, 1.3);
  EXPECT_EQ(out.desired.velocity_mps, 0.1);
  EXPECT_EQ(out.desired.acceleration_mps2, 0.2);
  EXPECT_EQ(out.mode, LiftMode::Planned);
  lift_command_t msg{};
  loop.ctl.fill(msg, 1234, out, loop.env.lift(out.desired, 100.0, true, true));
  EXPECT_EQ(msg.mode, lift_command_t::MODE_PLANNED);
  EXPECT_EQ(msg.utime, 1234);
}

TEST(Controller, FillsTheLiftCommand) {
  Loop loop;
  loop.ctl.set_support_ratio(0.4);
  loop.ctl.set_mode(LiftMode::ConstantForce);
  for (int k = 0; k < 3000; ++k) loop.step();
  lift_command_t msg{};
  loop.ctl.fill(msg, 42, loop.out, loop.res);
  EXPECT_EQ(msg.mode, lift_command_t::MODE_CONSTANT_FORCE);
  EXPECT_DOUBLE_EQ(msg.position_m, loop.res.commanded.z);
  EXPECT_DOUBLE_EQ(msg.velocity_mps, loop.res.commanded.v);
  EXPECT_NEAR(msg.support_ratio, 0.4, 1e-12);
  EXPECT_NEAR(msg.force_n, 0.4 * 75 * kG, 1e-9);
  EXPECT_EQ(msg.beta, 0.0);
  EXPECT_EQ(msg.limited, loop.res.limited);
}

TEST(Controller, RejectsBadGainsAndNonFiniteSettings) {
  ControllerGains g;
  g.admittance_damping_nspm = 0.0;
  try {
    BwsController c(g, DeviceConfig{}.lift, kDt);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("admittance_damping_nspm"));
  }
  for (double ff : {-0.1, 1.5, std::nan("")}) {
    ControllerGains bad;
    bad.prediction_feedforward = ff;
    try {
      BwsController c(bad, DeviceConfig{}.lift, kDt);
      FAIL() << ff;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("prediction_feedforward"));
      EXPECT_THAT(e.what(), HasSubstr("must be in [0, 1]"));
    }
  }
  BwsController c(ControllerGains{}, DeviceConfig{}.lift, kDt);
  EXPECT_FALSE(c.set_beta(std::nan("")));
  EXPECT_FALSE(c.set_support_ratio(std::nan("")));
  EXPECT_TRUE(c.set_beta(2.0));  // clamped to 1
  EXPECT_TRUE(c.set_mode(LiftMode::Hold));
  EXPECT_FALSE(c.set_mode(static_cast<LiftMode>(7)));  // e.g. a bad integer from a script
  EXPECT_EQ(c.mode(), LiftMode::Hold);
}

}  // namespace
}  // namespace bws::motion
