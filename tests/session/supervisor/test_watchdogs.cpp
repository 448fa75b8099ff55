// Each watchdog fires at its configured timeout (never before, in simulated
// time), reaches its safe state within two control periods after the timeout,
// and publishes its cause and a text naming what went wrong.
#include "bws/harness_force_t.hpp"
#include "rig.hpp"
#include "session/supervisor/safety_message.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace bws::supervisor {
namespace {

using ::testing::HasSubstr;
using test::Rig;
using msg = bws::safety_state_t;

struct Fired {
  bool found = false;
  Transition transition;
  msg message;
};

// The transition that raised `fault`, formatted as published.
Fired find_raised(Rig& r, Fault fault) {
  Fired out;
  for (const Transition& t : r.drain()) {
    if (t.kind != TransitionKind::FaultRaised || t.fault != fault) continue;
    out.found = true;
    out.transition = t;
    out.message = format_transition(t, r.config);
    break;
  }
  return out;
}

// The timing contract: starved at `last_good_us`, the supervisor stays normal
// through last_good + timeout, and is in `target` by last_good + timeout + 2 periods.
Fired expect_fires_at_timeout(Rig& r, int64_t last_good_us, double timeout_s, SafeState target, Fault fault) {
  const int64_t expiry = last_good_us + std::llround(timeout_s * 1e6);
  while (r.in.t_us + r.period_us <= expiry) {
    r.step();
    EXPECT_EQ(r.sup.state(), SafeState::Normal) << fault_name(fault) << " fired early, at t - expiry = "
                                                << r.in.t_us - expiry << " us";
  }
  while (r.in.t_us < expiry + 2 * r.period_us && r.sup.state() == SafeState::Normal) r.step();
  EXPECT_EQ(r.sup.state(), target) << fault_name(fault);
  EXPECT_LE(r.in.t_us - expiry, 2 * r.period_us) << fault_name(fault);
  Fired f = find_raised(r, fault);
  EXPECT_TRUE(f.found) << fault_name(fault);
  EXPECT_GT(f.transition.t_us, expiry) << fault_name(fault);
  EXPECT_EQ(f.transition.from, SafeState::Normal);
  EXPECT_EQ(f.transition.to, target);
  return f;
}

TEST(Watchdog, HealthySessionStaysNormal) {
  Rig r;
  r.run_until(r.in.t_us + 3'000'000);
  EXPECT_EQ(r.sup.state(), SafeState::Normal);
  EXPECT_TRUE(r.sup.active().empty());
  EXPECT_TRUE(r.drain().empty());
}

TEST(Watchdog, EachImuGoesStaleAtItsTimeoutAndIsNamed) {
  const char* names[] = {"pelvis", "thigh_r", "shank_r", "thigh_l", "shank_l"};
  for (int s = 0; s < kNumSegments; ++s) {
    Rig r;
    r.run_until(r.in.t_us + 100'000);
    const int64_t last = r.in.t_us;
    r.imu_alive[s] = false;
    const Fired f = expect_fires_at_timeout(r, last, r.config.watchdogs.imu_stale_s, SafeState::Degrade,
                                            imu_stale_fault(static_cast<Segment>(s)));
    EXPECT_EQ(f.message.cause, msg::CAUSE_IMU_STALE);
    EXPECT_EQ(f.message.state, msg::STATE_DEGRADE);
    EXPECT_EQ(f.message.previous_state, msg::STATE_NORMAL);
    EXPECT_EQ(f.message.text, std::string("IMU ") + names[s] + " stale for 51 ms (limit 50 ms)");
  }
}

TEST(Watchdog, ImuThatNeverReportsTripsOneTimeoutAfterStart) {
  Rig r;
  // The rig's first tick (at construction) fed every sensor; a fresh supervisor whose
  // thigh_l never reports at all still trips, measured from its first tick.
  Supervisor sup(r.config);
  SupervisorInputs in = r.in;
  in.imu_last_sample_us[index(Segment::ThighL)] = kNever;
  const int64_t start = in.t_us;
  for (; in.t_us <= start + 50'000; in.t_us += 1000) {
    for (int s = 0; s < kNumSegments; ++s)
      if (s != index(Segment::ThighL)) in.imu_last_sample_us[s] = in.t_us;
    in.lift.t_us = in.treadmill.t_us = in.force.t_us = in.script_heartbeat_us = in.t_us;
    in.force.force_n += 1.0;
    sup.tick(in);
    ASSERT_EQ(sup.state(), SafeState::Normal) << in.t_us - start;
  }
  sup.tick(in);
  EXPECT_EQ(sup.state(), SafeState::Degrade);
  EXPECT_TRUE(sup.active().has(Fault::ImuStaleThighL));
}

TEST(Watchdog, DriveHeartbeatFlagLostHoldsAtOnce) {
  Rig r;
  r.step();
  r.in.lift.heartbeat_ok = false;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Hold);
  const Fired f = find_raised(r, Fault::LiftHeartbeatLost);
  ASSERT_TRUE(f.found);
  EXPECT_EQ(f.message.cause, msg::CAUSE_HEARTBEAT_LOST);
  EXPECT_EQ(f.message.text, "lift heartbeat lost (heartbeat consumer timeout)");
}

TEST(Watchdog, DriveFeedbackNotFreshTimesOut) {
  {
    Rig r;
    r.run_until(r.in.t_us + 20'000);
    const int64_t last = r.in.t_us;
    r.lift_alive = false;
    const Fired f = expect_fires_at_timeout(r, last, r.config.watchdogs.heartbeat_timeout_s, SafeState::Hold,
                                            Fault::LiftHeartbeatLost);
    EXPECT_EQ(f.message.text, "lift sent no fresh feedback for 101 ms (limit 100 ms)");
  }
  {
    Rig r;
    const int64_t last = r.in.t_us;
    r.treadmill_alive = false;
    const Fired f = expect_fires_at_timeout(r, last, r.config.watchdogs.heartbeat_timeout_s, SafeState::Hold,
                                            Fault::TreadmillHeartbeatLost);
    EXPECT_EQ(f.message.cause, msg::CAUSE_HEARTBEAT_LOST);
    EXPECT_THAT(f.message.text, HasSubstr("treadmill sent no fresh feedback"));
  }
}

TEST(Watchdog, DriveInFaultQuickStops) {
  const devices::DriveState fault_states[] = {devices::DriveState::Fault, devices::DriveState::FaultReactionActive};
  for (const auto s : fault_states) {
    Rig r;
    r.step();
    r.in.lift.state = s;
    r.in.lift.error_code = 0x7310;
    r.step();
    EXPECT_EQ(r.sup.state(), SafeState::Stop);
    const Fired f = find_raised(r, Fault::LiftDriveFault);
    ASSERT_TRUE(f.found);
    EXPECT_EQ(f.message.cause, msg::CAUSE_DRIVE_FAULT);
    EXPECT_EQ(f.message.state, msg::STATE_STOP);
    EXPECT_EQ(f.message.text, std::string("lift drive in fault (state: ") + devices::drive_state_name(s) +
                                  ", error code 0x7310)");
  }
  Rig r;
  r.in.treadmill.error_code = 0x2310;  // EMCY while still enabled
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Stop);
  const Fired f = find_raised(r, Fault::TreadmillDriveError);
  ASSERT_TRUE(f.found);
  EXPECT_EQ(f.message.cause, msg::CAUSE_EMCY);
  EXPECT_EQ(f.message.text, "treadmill drive reports an error (state: operation enabled, error code 0x2310)");
}

TEST(Watchdog, LoadCellOutOfRangeHolds) {
  const std::function<void(devices::ForceReading&)> faults[] = {
      [](devices::ForceReading& f) { f.status = bws::harness_force_t::STATUS_OVER_RANGE; },
      [](devices::ForceReading& f) { f.force_n = 1500.5; },
      [](devices::ForceReading& f) { f.force_n = -200.5; },
      [](devices::ForceReading& f) { f.force_n = std::nan(""); },
  };
  for (const auto& inject : faults) {
    Rig r;
    r.force_frozen = true;  // keep delivering the injected reading
    inject(r.in.force);
    r.step();
    EXPECT_EQ(r.sup.state(), SafeState::Hold);
    const Fired f = find_raised(r, Fault::LoadCellRange);
    ASSERT_TRUE(f.found);
    EXPECT_EQ(f.message.cause, msg::CAUSE_LOADCELL_RANGE);
    if (r.in.force.status != 0)  // in range, flagged by the sensor itself: the flag is named
      EXPECT_THAT(f.message.text, HasSubstr("flagged by the sensor: over range (status 0x1)"));
    else
      EXPECT_THAT(f.message.text, HasSubstr("outside its range [-200, 1500] N"));
  }
  Rig r;
  r.force_frozen = true;
  r.in.force.force_n = 1600;
  r.step();
  const Fired f = find_raised(r, Fault::LoadCellRange);
  ASSERT_TRUE(f.found);
  EXPECT_EQ(f.message.text, "load cell reading 1600.0 N outside its range [-200, 1500] N (status 0x0)");
  // A stale flag and a bit no sensor defines, on a reading inside the range.
  Rig g;
  g.force_frozen = true;
  g.in.force.status = bws::harness_force_t::STATUS_STALE | 0x100;
  g.step();
  const Fired s = find_raised(g, Fault::LoadCellRange);
  ASSERT_TRUE(s.found);
  EXPECT_THAT(s.message.text, HasSubstr("N flagged by the sensor: stale, unknown bits 0x100 (status 0x104)"));
  // The stale flag alone is the driver's "no fresh reading lately": that is
  // the stale watchdog's to judge (in watched time), not a range fault.
  Rig stale_only;
  stale_only.force_frozen = false;
  stale_only.in.force.status = bws::harness_force_t::STATUS_STALE;
  stale_only.run_until(stale_only.in.t_us + 10'000);
  EXPECT_EQ(stale_only.sup.state(), SafeState::Normal);
  EXPECT_FALSE(find_raised(stale_only, Fault::LoadCellRange).found);
}

TEST(Watchdog, LoadCellStaleAtForceStaleTimeout) {
  Rig r;
  r.run_until(r.in.t_us + 10'000);
  const int64_t last = r.in.t_us;
  r.force_alive = false;
  const Fired f =
      expect_fires_at_timeout(r, last, r.config.watchdogs.force_stale_s, SafeState::Hold, Fault::LoadCellStale);
  EXPECT_EQ(f.message.cause, msg::CAUSE_LOADCELL_RANGE);
  EXPECT_EQ(f.message.text, "load cell sent no fresh reading for 21 ms (limit 20 ms)");
}

TEST(Watchdog, LoadCellStuckWhileFreshReadingsArrive) {
  Rig r;
  r.run_until(r.in.t_us + 50'000);
  r.force_frozen = true;  // from now on, the same value over and over
  const int64_t held_since = r.in.t_us;
  const double held = r.in.force.force_n;
  const Fired f =
      expect_fires_at_timeout(r, held_since, r.config.load_cell.stuck_window_s, SafeState::Hold, Fault::LoadCellStuck);
  EXPECT_EQ(f.message.cause, msg::CAUSE_LOADCELL_STUCK);
  char expected[96];
  std::snprintf(expected, sizeof expected, "load cell stuck at %.1f N for 501 ms (window 500 ms)", held);
  EXPECT_EQ(f.message.text, expected);
}

TEST(Watchdog, LoadCellChangesWithinToleranceCountAsStuck) {
  DeviceConfig c;
  c.load_cell.stuck_tolerance_n = 0.5;
  Rig r(c);
  r.force_frozen = true;
  const int64_t held_since = r.in.t_us;  // the value read at this tick is the reference
  const double base = r.in.force.force_n;
  int k = 0;
  while (r.sup.state() == SafeState::Normal && r.in.t_us < held_since + 600'000) {
    r.in.force.force_n = base + ((k++ % 2) ? 0.4 : -0.4);  // dithers inside the tolerance
    r.step();
  }
  EXPECT_EQ(r.sup.state(), SafeState::Hold);
  EXPECT_TRUE(r.sup.active().has(Fault::LoadCellStuck));
  EXPECT_GT(r.in.t_us, held_since + 500'000);
  EXPECT_LE(r.in.t_us, held_since + 502'000);
}

TEST(Watchdog, SlowLoadCellIsNeitherStaleNorStuck) {
  Rig r;
  r.force_every = 10;  // 100 Hz load cell, well inside force_stale_s = 20 ms
  r.run_until(r.in.t_us + 2'000'000);
  EXPECT_EQ(r.sup.state(), SafeState::Normal);
}

TEST(Watchdog, PredictionMissingAfterCycleEnd) {
  Rig r;
  r.in.last_cycle_end_us = r.in.t_us;
  r.run_until(r.in.t_us + 150'000);
  r.in.last_prediction_us = r.in.t_us;  // answered in time
  r.run_until(r.in.t_us + 1'000'000);
  EXPECT_EQ(r.sup.state(), SafeState::Normal);

  r.in.last_cycle_end_us = r.in.t_us;  // the next cycle ends; no prediction comes
  const Fired f = expect_fires_at_timeout(r, r.in.last_cycle_end_us, r.config.watchdogs.prediction_timeout_s,
                                          SafeState::Degrade, Fault::PredictionMissing);
  EXPECT_EQ(f.message.cause, msg::CAUSE_PREDICTION);
  EXPECT_EQ(f.message.text, "no CoM prediction 301 ms after the gait cycle ended (limit 300 ms)");
}

TEST(Watchdog, ImplausiblePredictionDegradesAtOnce) {
  Rig r;
  r.in.last_cycle_end_us = r.in.t_us;
  r.step();
  r.in.last_refused_prediction_us = r.in.t_us;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Degrade);
  const Fired f = find_raised(r, Fault::PredictionImplausible);
  ASSERT_TRUE(f.found);
  EXPECT_EQ(f.message.text, "CoM prediction refused as implausible");
  // A refused prediction answers the cycle: it is not also "missing".
  r.run_until(r.in.t_us + 500'000);
  EXPECT_FALSE(r.sup.active().has(Fault::PredictionMissing));
  // An accepted one clears the cause; the state stays until resume.
  r.in.last_prediction_us = r.in.t_us;
  r.step();
  EXPECT_FALSE(r.sup.active().has(Fault::PredictionImplausible));
  EXPECT_EQ(r.sup.state(), SafeState::Degrade);
}

TEST(Watchdog, ScriptErrorAndSilentHost) {
  {
    Rig r;
    r.in.script_error = true;
    r.step();
    EXPECT_EQ(r.sup.state(), SafeState::Hold);
    const Fired f = find_raised(r, Fault::ScriptError);
    ASSERT_TRUE(f.found);
    EXPECT_EQ(f.message.cause, msg::CAUSE_SCRIPT_ERROR);
  }
  Rig r;
  const int64_t last = r.in.t_us;
  r.script_alive = false;
  const Fired f =
      expect_fires_at_timeout(r, last, r.config.watchdogs.script_timeout_s, SafeState::Hold, Fault::ScriptSilent);
  EXPECT_EQ(f.message.cause, msg::CAUSE_SCRIPT_ERROR);
  EXPECT_EQ(f.message.text, "protocol host silent for 51 ms (limit 50 ms)");
}

TEST(Watchdog, ConsoleLinkMattersOnlyDuringConsoleMotion) {
  Rig r;
  r.in.console_connected = true;
  r.in.console_heartbeat_us = r.in.t_us;
  r.run_until(r.in.t_us + 2'000'000);  // silent console, but nothing it commanded is moving
  EXPECT_EQ(r.sup.state(), SafeState::Normal);

  r.in.console_heartbeat_us = r.in.t_us;
  r.in.console_motion_active = true;
  const Fired f = expect_fires_at_timeout(r, r.in.console_heartbeat_us, r.config.watchdogs.console_timeout_s,
                                          SafeState::Hold, Fault::ConsoleLost);
  EXPECT_EQ(f.message.cause, msg::CAUSE_CONSOLE_LOST);
  EXPECT_EQ(f.message.text, "console link silent during a console-commanded motion for 501 ms (limit 500 ms)");

  Rig closed;
  closed.in.console_connected = false;
  closed.in.console_heartbeat_us = closed.in.t_us;
  closed.in.console_motion_active = true;
  closed.step();
  EXPECT_EQ(closed.sup.state(), SafeState::Hold);
  const Fired g = find_raised(closed, Fault::ConsoleLost);
  ASSERT_TRUE(g.found);
  EXPECT_EQ(g.message.text, "console disconnected during a console-commanded motion");
}

TEST(Watchdog, BusOffQuickStops) {
  Rig r;
  r.in.bus_off = true;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Stop);
  const Fired f = find_raised(r, Fault::BusOff);
  ASSERT_TRUE(f.found);
  EXPECT_EQ(f.message.text, "CAN bus-off");
  EXPECT_EQ(f.message.cause, msg::CAUSE_BUS_OFF);
}

TEST(Watchdog, OperatorStopAndPause) {
  Rig r;
  r.in.operator_pause = true;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Hold);
  Fired f = find_raised(r, Fault::OperatorPause);
  ASSERT_TRUE(f.found);
  EXPECT_EQ(f.message.cause, msg::CAUSE_OPERATOR);
  EXPECT_EQ(f.message.text, "operator pause");
  r.in.operator_stop = true;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Stop);
  f = find_raised(r, Fault::OperatorStop);
  ASSERT_TRUE(f.found);
  EXPECT_EQ(f.transition.from, SafeState::Hold);
  EXPECT_EQ(f.message.text, "operator stop");
}

TEST(Watchdog, TimingHoldsAtTheSlowestAndFastestControlRates) {
  for (const double rate : {100.0, 10000.0}) {
    DeviceConfig c;
    c.control.rate_hz = rate;
    Rig r(c);
    r.run_until(r.in.t_us + 30'000);
    const int64_t last = r.in.t_us;
    r.imu_alive[index(Segment::ShankR)] = false;
    const Fired f = expect_fires_at_timeout(r, last, c.watchdogs.imu_stale_s, SafeState::Degrade, Fault::ImuStaleShankR);
    EXPECT_TRUE(f.found) << rate;
  }
}

// The engine descheduled for 80 ms (docs/safety.md, watched time): the
// frames of every sensor waited in the socket, and the load cell, which
// answers the master's SYNC, answers one tick after the loop is back. None of
// them was silent: the state stays normal, and the stall is counted.
TEST(Watchdog, TheLoopsOwnStallIsNotTheSensorsSilence) {
  Rig r;
  r.run_until(r.in.t_us + 30'000);
  r.stall(80'000);  // past the IMU (50 ms), script (50 ms) and load-cell (20 ms) limits, short of the drives' 100 ms
  r.force_alive = false;  // no SYNC was sent during the stall: no reading at the first tick back
  r.step();
  r.force_alive = true;
  r.run_until(r.in.t_us + 200'000);
  EXPECT_EQ(r.sup.state(), SafeState::Normal);
  EXPECT_TRUE(r.drain().empty());
  EXPECT_EQ(r.sup.loop_stalls(), 1);
  EXPECT_EQ(r.sup.longest_tick_gap_us(), 81'000);
}

// A sensor that fell silent before a stall and stays silent after it is
// still caught: its age counts the time the loop was watching, 30 ms before
// the stall and one period of it, so it fires 20 ms after the stall, not never.
TEST(Watchdog, ASensorSilentAcrossALoopStallIsStillCaught) {
  Rig r;
  r.run_until(r.in.t_us + 30'000);
  const int64_t last = r.in.t_us;
  r.imu_alive[index(Segment::ThighL)] = false;
  r.run_until(last + 30'000);
  r.stall(40'000);
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Normal) << "watched age 31 ms at the first tick back";
  // Watched since `last`: 30 ms + 1 period (the resumed tick) + the ticks after.
  const int64_t expiry = r.in.t_us + (50'000 - 31'000);
  while (r.in.t_us + r.period_us <= expiry) {
    r.step();
    ASSERT_EQ(r.sup.state(), SafeState::Normal) << "fired early at t - expiry = " << r.in.t_us - expiry << " us";
  }
  while (r.in.t_us < expiry + 2 * r.period_us && r.sup.state() == SafeState::Normal) r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Degrade);
  const Fired f = find_raised(r, Fault::ImuStaleThighL);
  ASSERT_TRUE(f.found);
  EXPECT_NEAR(f.transition.detail.age_s, 0.051, 0.0015);
}

// Late ticks of a loaded machine (one or two periods) are not stalls: a
// sensor's age is plain session time then.
TEST(Watchdog, ATickOnePeriodLateIsNotAStall) {
  Rig r;
  r.run_until(r.in.t_us + 30'000);
  for (int i = 0; i < 20; ++i) {
    r.stall(r.period_us);
    r.step();
  }
  EXPECT_EQ(r.sup.loop_stalls(), 0);
  const int64_t last = r.in.t_us;
  r.script_alive = false;
  for (int i = 0; i < 40; ++i) {  // 2 ms per tick: 80 ms of session time
    r.stall(r.period_us);
    r.step();
  }
  EXPECT_EQ(r.sup.state(), SafeState::Hold);
  const Fired f = find_raised(r, Fault::ScriptSilent);
  ASSERT_TRUE(f.found);
  EXPECT_LE(f.transition.t_us - last, 50'000 + 2 * 2 * r.period_us);
}

}  // namespace
}  // namespace bws::supervisor
