// The simulated devices (devices::LiftDrive, TreadmillDrive, LoadCell) on the plant.
#include "bws/harness_force_t.hpp"
#include "core/error.hpp"
#include "hardware/sim/sim_lift_drive.hpp"
#include "hardware/sim/sim_load_cell.hpp"
#include "hardware/sim/sim_treadmill_drive.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace bws::sim {
namespace {

using devices::DriveState;
using devices::Lifecycle;
using ::testing::HasSubstr;

constexpr double kLiftStartM = 1.45;  // the lift's height when each rig starts [m]

struct Rig {
  DeviceConfig config;
  Plant plant{PlantParameters::reference(), config, kLiftStartM};
  SimLiftDrive lift{plant, config};
  SimTreadmillDrive treadmill{plant, config};
  SimLoadCell load_cell{plant, config};
  void tick(int n = 1) {
    for (int i = 0; i < n; ++i) plant.step(1e-3);
  }
};

TEST(SimLiftDrive, LifecycleAndDriveStates) {
  Rig r;
  EXPECT_EQ(r.lift.read().state, DriveState::NotReadyToSwitchOn);
  try {
    r.lift.activate();
    FAIL() << "activated before configure";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("sim_lift: activate() needs configure() first"));
  }
  r.lift.configure();
  EXPECT_EQ(r.lift.lifecycle(), Lifecycle::Configured);
  EXPECT_EQ(r.lift.read().state, DriveState::SwitchOnDisabled);
  r.lift.activate();
  const devices::LiftFeedback fb = r.lift.read();
  EXPECT_EQ(fb.state, DriveState::OperationEnabled);
  EXPECT_EQ(fb.statusword & 0x006F, 0x0027);  // CiA 402 operation enabled
  EXPECT_TRUE(fb.fresh);
  EXPECT_TRUE(fb.homed);
  EXPECT_NEAR(fb.position_m, kLiftStartM, 1e-6);
  r.lift.deactivate();
  EXPECT_EQ(r.lift.lifecycle(), Lifecycle::Configured);
  EXPECT_EQ(r.lift.read().state, DriveState::SwitchOnDisabled);
  EXPECT_FALSE(r.plant.lift().enabled());
}

TEST(SimLiftDrive, TracksSetpointsClampedToTheConfiguredRange) {
  Rig r;
  r.lift.configure();
  r.lift.activate();
  for (int i = 0; i < 500; ++i) {
    r.lift.write({kLiftStartM + 0.01, 0.0, 0.0});
    r.tick();
  }
  EXPECT_NEAR(r.lift.read().position_m, kLiftStartM + 0.01, 1e-4);
  // The drive's software limit: a target above position_max_m is held at the limit.
  DeviceConfig low = r.config;
  low.lift.position_max_m = kLiftStartM + 0.015;
  SimLiftDrive limited(r.plant, low);
  limited.configure();
  limited.activate();
  for (int i = 0; i < 500; ++i) {
    limited.write({kLiftStartM + 0.019, 0.0, 0.0});
    r.tick();
  }
  EXPECT_NEAR(limited.read().position_m, low.lift.position_max_m, 1e-4);
  limited.write({std::nan(""), 0.0, 0.0});  // garbage is ignored: the last target stays
  r.tick(100);
  EXPECT_NEAR(limited.read().position_m, low.lift.position_max_m, 1e-4);
}

TEST(SimLiftDrive, QuickStopDeceleratesAtTheDocumentedRateAndHolds) {
  Rig r;
  r.lift.configure();
  r.lift.activate();
  // Ramp up at 0.2 m/s.
  double u = kLiftStartM;
  for (int i = 0; i < 300; ++i) {
    u += 0.2e-3;
    r.lift.write({u, 0.2, 0.0});
    r.tick();
  }
  const double v0 = r.lift.read().velocity_mps;
  ASSERT_NEAR(v0, 0.2, 0.01);
  r.lift.quick_stop();
  EXPECT_EQ(r.lift.read().state, DriveState::QuickStopActive);
  const double d = r.plant.parameters().lift.quick_stop_decel_mps2;  // 2 m/s^2: stops in 0.1 s
  for (int i = 0; i < 50; ++i) {
    r.lift.write({u + 1.0, 1.0, 0.0});  // ignored while quick stop is active
    r.lift.read();
    r.tick();
  }
  // Half way: 0.05 s at 2 m/s^2 -> 0.1 m/s (plus the drive's tracking lag).
  EXPECT_NEAR(r.lift.read().velocity_mps, v0 - d * 0.05, 0.03);
  for (int i = 0; i < 400; ++i) {
    r.lift.read();
    r.tick();
  }
  const double held = r.lift.read().position_m;
  for (int i = 0; i < 200; ++i) {
    r.lift.read();
    r.tick();
  }
  EXPECT_NEAR(r.lift.read().position_m, held, 2e-5);
  EXPECT_NEAR(held, u + v0 * v0 / (2.0 * d), 5e-3);  // stopping distance v^2 / 2d beyond the last target
  EXPECT_EQ(r.lift.read().state, DriveState::QuickStopActive);
  r.lift.activate();  // back to operation enabled
  EXPECT_EQ(r.lift.read().state, DriveState::OperationEnabled);
}

TEST(SimLiftDrive, DriveFaultAndFaultReset) {
  Rig r;
  r.lift.configure();
  r.lift.activate();
  r.lift.inject_drive_fault(0x2310);
  devices::LiftFeedback fb = r.lift.read();
  EXPECT_EQ(fb.state, DriveState::Fault);
  EXPECT_EQ(fb.error_code, 0x2310);
  EXPECT_EQ(fb.statusword & 0x004F, 0x0008);
  r.lift.fault_reset();  // the injected cause is still there
  EXPECT_EQ(r.lift.read().state, DriveState::Fault);
  try {
    r.lift.activate();
    FAIL() << "enabled while faulted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot enable the lift: drive fault 0x2310"));
  }
  r.lift.inject_drive_fault(0);
  r.lift.fault_reset();
  fb = r.lift.read();
  EXPECT_EQ(fb.state, DriveState::SwitchOnDisabled);
  EXPECT_EQ(fb.error_code, 0);
  r.lift.activate();
  EXPECT_EQ(r.lift.read().state, DriveState::OperationEnabled);
}

TEST(SimLiftDrive, LinkFaultsStaleDropoutHeartbeat) {
  Rig r;
  r.lift.configure();
  r.lift.activate();
  const devices::LiftFeedback first = r.lift.read();
  r.tick(5);
  r.lift.link_faults().dropout_reads = 2;
  EXPECT_FALSE(r.lift.read().fresh);
  EXPECT_FALSE(r.lift.read().fresh);
  EXPECT_TRUE(r.lift.read().fresh);
  r.lift.link_faults().stale = true;
  const devices::LiftFeedback last = r.lift.read();
  r.tick(5);
  const devices::LiftFeedback stale = r.lift.read();
  EXPECT_FALSE(stale.fresh);
  EXPECT_EQ(stale.t_us, 5000);  // the data of the last delivered read
  EXPECT_GT(stale.t_us, first.t_us);
  EXPECT_FALSE(last.fresh);
  r.lift.link_faults().stale = false;
  r.lift.link_faults().heartbeat_lost = true;
  const devices::LiftFeedback hb = r.lift.read();
  EXPECT_FALSE(hb.heartbeat_ok);
  EXPECT_FALSE(hb.fresh);
  r.lift.link_faults().heartbeat_lost = false;
  EXPECT_TRUE(r.lift.read().heartbeat_ok);
}

TEST(SimTreadmillDrive, RunsTheBeltAndReportsFaults) {
  Rig r;
  r.treadmill.configure();
  r.treadmill.activate();
  for (int i = 0; i < 3000; ++i) {
    r.treadmill.write(1.0);
    r.tick();
  }
  devices::TreadmillFeedback fb = r.treadmill.read();
  EXPECT_EQ(fb.state, DriveState::OperationEnabled);
  EXPECT_NEAR(fb.speed_mps, 1.0, 1e-3);
  r.treadmill.write(3.0);  // clamped to treadmill.speed_max_mps (2 m/s), not a fault
  EXPECT_DOUBLE_EQ(r.plant.belt().target_mps(), r.config.treadmill.speed_max_mps);
  r.treadmill.inject_drive_fault(0x8400);
  fb = r.treadmill.read();
  EXPECT_EQ(fb.state, DriveState::Fault);
  EXPECT_EQ(fb.error_code, 0x8400);
  r.treadmill.link_faults().heartbeat_lost = true;
  EXPECT_FALSE(r.treadmill.read().heartbeat_ok);
  r.treadmill.link_faults().heartbeat_lost = false;
  r.treadmill.inject_drive_fault(0);
  r.treadmill.fault_reset();
  EXPECT_EQ(r.treadmill.read().state, DriveState::SwitchOnDisabled);
}

TEST(SimLoadCell, FreshReadingsStatusAndFaults) {
  Rig r;
  r.load_cell.configure();
  r.load_cell.activate();
  devices::ForceReading f = r.load_cell.read();
  EXPECT_TRUE(f.fresh);
  EXPECT_NEAR(f.force_n, r.plant.harness_force_n(), 10.0);
  EXPECT_EQ(f.raw_counts, static_cast<int32_t>(std::lround(f.force_n * r.config.load_cell.counts_per_n)));
  EXPECT_FALSE(r.load_cell.read().fresh);  // no new reading within the same millisecond
  r.tick();
  EXPECT_TRUE(r.load_cell.read().fresh);
  // Sensor stale: readings stop, and after watchdogs.force_stale_s (20 ms) STATUS_STALE is set.
  r.load_cell.sensor_faults().stale = true;
  r.tick(10);
  f = r.load_cell.read();
  EXPECT_FALSE(f.fresh);
  EXPECT_EQ(f.status & harness_force_t::STATUS_STALE, 0);
  r.tick(15);
  f = r.load_cell.read();
  EXPECT_EQ(f.status & harness_force_t::STATUS_STALE, harness_force_t::STATUS_STALE);
  r.load_cell.sensor_faults().stale = false;
  r.tick();
  f = r.load_cell.read();
  EXPECT_TRUE(f.fresh);
  EXPECT_EQ(f.status, 0);
  r.load_cell.sensor_faults().over_range = true;
  r.tick();
  EXPECT_EQ(r.load_cell.read().status, harness_force_t::STATUS_OVER_RANGE);
  r.load_cell.sensor_faults().over_range = false;
  r.load_cell.link_faults().heartbeat_lost = true;
  r.tick();
  EXPECT_FALSE(r.load_cell.read().fresh);
  EXPECT_FALSE(r.load_cell.heartbeat_ok());
}

}  // namespace
}  // namespace bws::sim
