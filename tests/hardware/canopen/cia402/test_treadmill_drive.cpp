// CanTreadmillDrive (CSV) against the simulated node with a ramping belt.
#include "drive_rig.hpp"
#include "hardware/canopen/cia402/lift_drive.hpp"
#include "hardware/canopen/cia402/treadmill_drive.hpp"

#include <gtest/gtest.h>

namespace bws::cia402 {
namespace {

TEST(CanTreadmillDrive, RunsTheBeltAtTheTargetSpeedAndQuickStopsToZero) {
  testing::DriveRig<testing::BeltAxis> rig(2);
  CanTreadmillDrive drive(*rig.master_port, rig.options("treadmill", 2));
  rig.step();
  drive.configure();
  EXPECT_EQ(rig.node.mode_display(), 9);
  drive.activate();
  devices::TreadmillFeedback fb;
  for (int k = 0; k < 3000; ++k) {
    fb = drive.read();
    drive.write(1.0);
    rig.step();
  }
  // 0.5 m/s^2 ramp: at 1.0 m/s after 2 s, and reported in um/s.
  EXPECT_NEAR(fb.speed_mps, 1.0, 1e-6);
  EXPECT_EQ(fb.state, DriveState::OperationEnabled);
  EXPECT_TRUE(fb.fresh);
  EXPECT_TRUE(fb.heartbeat_ok);

  drive.quick_stop();
  for (int k = 0; k < 2500; ++k) {
    fb = drive.read();
    drive.write(1.0);
    rig.step();
  }
  EXPECT_EQ(fb.state, DriveState::QuickStopActive);
  EXPECT_NEAR(fb.speed_mps, 0.0, 1e-9);
}

}  // namespace
}  // namespace bws::cia402

namespace bws::cia402 {
namespace {

// Lift and treadmill on one wire: the lift driver produces SYNC, the
// treadmill driver does not; each master ignores the other node's frames.
TEST(CanDrivesOnOneBus, ShareOneSyncProducer) {
  SimClock clock;
  can::VirtualBus::Hub hub{&clock};
  auto lift_port = hub.connect("lift master");
  auto belt_port = hub.connect("treadmill master");
  auto lift_node_port = hub.connect("lift node");
  auto belt_node_port = hub.connect("treadmill node");
  testing::ServoAxis servo(1.1);
  testing::BeltAxis belt;
  SimDriveNode lift_node(*lift_node_port, 1, servo);
  SimDriveNode belt_node(*belt_node_port, 2, belt);
  int64_t last = 0;
  const auto service = [&] {
    const int64_t t = clock.now_ns() / 1000;
    servo.step((t - last) * 1e-6);
    belt.step((t - last) * 1e-6);
    last = t;
    lift_node.tick(t);
    belt_node.tick(t);
  };
  DriveOptions lo, to;
  lo.name = "lift";
  lo.node_id = 1;
  to.name = "treadmill";
  to.node_id = 2;
  to.sync_period_us = 0;  // the lift driver owns SYNC
  for (DriveOptions* o : {&lo, &to}) {
    o->clock = &clock;
    o->between_polls = service;
  }
  CanLiftDrive lift(*lift_port, lo);
  CanTreadmillDrive tread(*belt_port, to);
  service();
  lift.configure();
  tread.configure();
  lift.activate();
  tread.activate();
  devices::LiftFeedback lf;
  devices::TreadmillFeedback tf;
  devices::LiftSetpoint sp;
  sp.position_m = 1.15;
  for (int k = 0; k < 2500; ++k) {
    lf = lift.read();
    tf = tread.read();
    lift.write(sp);
    tread.write(0.8);
    clock.advance(1'000'000);
    service();
  }
  EXPECT_NEAR(lf.position_m, 1.15, 1e-5);
  EXPECT_NEAR(tf.speed_mps, 0.8, 1e-6);
  EXPECT_EQ(lift_node.syncs(), belt_node.syncs()) << "both nodes saw the same, single SYNC stream";
  EXPECT_NEAR(static_cast<double>(lift_node.syncs()), 2500.0, 1.0);
  EXPECT_EQ(lift.status().malformed_frames + tread.status().malformed_frames, 0u);
}

}  // namespace
}  // namespace bws::cia402
