// CanLiftDrive against the simulated drive node: configure by SDO, the walk to
// operation enabled, CSP tracking through RPDO/SYNC/TPDO, EMCY, heartbeat loss,
// quick stop, fault reset, homing and profile-position moves, and the errors
// of a drive that never enables or refuses its configuration.
#include "drive_rig.hpp"
#include "hardware/canopen/cia402/lift_drive.hpp"
#include "core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace bws::cia402 {
namespace {

using ::testing::HasSubstr;
using testing::DriveRig;
using testing::ServoAxis;

struct LiftRig : DriveRig<ServoAxis> {
  LiftRig() : DriveRig<ServoAxis>(1, ServoAxis(1.0)), drive(*master_port, options("lift")) {}
  // One control tick: read, write, then the plant and node advance 1 ms.
  devices::LiftFeedback tick(const devices::LiftSetpoint& sp) {
    const devices::LiftFeedback fb = drive.read();
    drive.write(sp);
    step();
    return fb;
  }
  void bring_up() {
    step();
    drive.configure();
    drive.activate();
  }
  CanLiftDrive drive;
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const bws::Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CanLiftDrive, ConfiguresActivatesAndTracksInCsp) {
  LiftRig rig;
  rig.bring_up();
  EXPECT_EQ(rig.drive.lifecycle(), devices::Lifecycle::Active);
  EXPECT_EQ(rig.node.mode_display(), 8);
  EXPECT_EQ(rig.node.tpdo_mapping(1).payload_bytes(), 6u);
  EXPECT_EQ(rig.node.state(), DriveState::OperationEnabled);
  EXPECT_NEAR(rig.axis.target(), 1.0, 1e-6) << "enabled bumplessly onto its own position";

  // A 0.2 Hz, 5 cm sine: the servo (tau 10 ms) follows within its lag.
  devices::LiftFeedback fb;
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * 1e-3;
    devices::LiftSetpoint sp;
    sp.position_m = 1.0 + 0.05 * std::sin(2 * M_PI * 0.2 * t);
    sp.velocity_mps = 0.05 * 2 * M_PI * 0.2 * std::cos(2 * M_PI * 0.2 * t);
    fb = rig.tick(sp);
    if (k > 10) worst = std::max(worst, std::abs(fb.position_m - (1.0 + 0.05 * std::sin(2 * M_PI * 0.2 * (t - 2e-3)))));
  }
  // Feedback is two ticks old (RPDO at k, TPDO read at k+1, ...), servo with
  // velocity feed-forward: error well under 0.2 mm.
  RecordProperty("worst_tracking_error_m", std::to_string(worst));
  EXPECT_LT(worst, 2e-4);
  EXPECT_TRUE(fb.fresh);
  EXPECT_EQ(fb.state, DriveState::OperationEnabled);
  EXPECT_EQ(fb.statusword & 0x6F, 0x27);
  EXPECT_TRUE(fb.heartbeat_ok);
  EXPECT_EQ(fb.error_code, 0);
  EXPECT_EQ(rig.drive.status().malformed_frames, 0u);
  EXPECT_GT(rig.node.syncs(), 2999u);
}

TEST(CanLiftDrive, DriveThatNeverEnablesEndsInAnErrorNamingNodeAndState) {
  LiftRig rig;
  rig.node.set_refuse_enable(true);
  rig.step();
  rig.drive.configure();
  const std::string msg = error_of([&] { rig.drive.activate(); });
  EXPECT_THAT(msg, HasSubstr("lift (node 1)"));
  EXPECT_THAT(msg, HasSubstr("did not reach operation enabled within 12 state-machine steps"));
  EXPECT_THAT(msg, HasSubstr("stuck in switch on disabled (statusword 0x0240)"));
  EXPECT_EQ(rig.drive.lifecycle(), devices::Lifecycle::Error);
  // The control path keeps working and reports, without throwing.
  const devices::LiftFeedback fb = rig.tick({});
  EXPECT_EQ(fb.state, DriveState::SwitchOnDisabled);
  EXPECT_EQ(rig.drive.status().lifecycle, devices::Lifecycle::Error);
}

TEST(CanLiftDrive, SdoAbortDuringConfigureNamesObjectAndAbortCode) {
  // A treadmill (CSV-only) node answering at the lift's node id.
  DriveRig<testing::BeltAxis> rig;
  CanLiftDrive drive(*rig.master_port, rig.options("lift"));
  rig.step();
  const std::string msg = error_of([&] { drive.configure(); });
  EXPECT_THAT(msg, HasSubstr("lift (node 1): configure: SDO download 0x6060:00 to node 1 aborted: 0x06090030"));
  EXPECT_EQ(drive.lifecycle(), devices::Lifecycle::Error);
}

TEST(CanLiftDrive, SilentNodeTimesOutInsteadOfHanging) {
  DriveRig<ServoAxis> rig;
  cia402::DriveOptions o = rig.options("lift");
  o.between_polls = nullptr;  // the node is never stepped: it never answers
  CanLiftDrive drive(*rig.master_port, o);
  const std::string msg = error_of([&] { drive.configure(); });
  EXPECT_THAT(msg, HasSubstr("lift (node 1): configure: SDO download 0x6060:00 to node 1 aborted by client: 0x05040000"));
  EXPECT_THAT(msg, HasSubstr("no response in 100 ms), 10 attempts: no drive answers as node 1"));
  EXPECT_EQ(rig.clock.now_ns(), 1'000'000'000) << "ten timeouts of simulated time";
}

// A drive still booting when the session starts answers its first SDO late:
// the first request is sent again, and configure goes on once it answers.
TEST(CanLiftDrive, ANodeThatWakesUpLateIsConfiguredOnALaterAttempt) {
  DriveRig<ServoAxis> rig;
  cia402::DriveOptions o = rig.options("lift");
  auto service = o.between_polls;
  o.between_polls = [&] {
    if (rig.clock.now_ns() >= 350'000'000) service();  // silent for the first 350 ms
  };
  CanLiftDrive drive(*rig.master_port, o);
  EXPECT_NO_THROW(drive.configure());
  EXPECT_EQ(drive.lifecycle(), devices::Lifecycle::Configured);
  EXPECT_GE(rig.clock.now_ns(), 350'000'000);
  EXPECT_LT(rig.clock.now_ns(), 500'000'000) << "answered on the fourth attempt";
}

TEST(CanLiftDrive, BusOffDuringConfigureIsAnError) {
  LiftRig rig;
  rig.step();
  rig.hub.set_bus_off(true);
  const std::string msg = error_of([&] { rig.drive.configure(); });
  EXPECT_THAT(msg, HasSubstr("lift (node 1): configure: SDO download 0x6060:00 node 1: bus"));
  EXPECT_THAT(msg, HasSubstr("refused the request"));
  EXPECT_GT(rig.drive.status().send_failures, 0u) << "the NMT command was refused too";
}

TEST(CanLiftDrive, HeartbeatLossIsReportedWithinTheTimeout) {
  LiftRig rig;
  rig.bring_up();
  devices::LiftSetpoint hold;
  hold.position_m = 1.0;
  // Not ok until the first beat (20 ms period after boot), then steadily ok.
  EXPECT_FALSE(rig.tick(hold).heartbeat_ok);
  for (int k = 0; k < 30; ++k) rig.tick(hold);
  for (int k = 0; k < 50; ++k) ASSERT_TRUE(rig.tick(hold).heartbeat_ok) << k;
  rig.node.set_heartbeat_enabled(false);
  int lost_after = -1;
  for (int k = 0; k < 200 && lost_after < 0; ++k)
    if (!rig.tick(hold).heartbeat_ok) lost_after = k;
  // Timeout 100 ms after the last beat (period 20 ms): lost between 80 and 102 ticks.
  EXPECT_GE(lost_after, 80);
  EXPECT_LE(lost_after, 102);
}

TEST(CanLiftDrive, DriveFaultGivesEmcyCodeAndNoAutomaticReenable) {
  LiftRig rig;
  rig.bring_up();
  devices::LiftSetpoint hold;
  hold.position_m = 1.0;
  for (int k = 0; k < 5; ++k) rig.tick(hold);
  rig.axis.raise_fault(0x2310);  // over-current
  devices::LiftFeedback fb;
  for (int k = 0; k < 5; ++k) fb = rig.tick(hold);
  EXPECT_EQ(fb.state, DriveState::Fault);
  EXPECT_EQ(fb.error_code, 0x2310);
  EXPECT_FALSE(rig.axis.enabled());

  rig.drive.fault_reset();
  for (int k = 0; k < 5; ++k) fb = rig.tick(hold);
  EXPECT_EQ(fb.state, DriveState::SwitchOnDisabled) << "reset, and stays disabled until activate()";
  EXPECT_EQ(fb.error_code, 0) << "the error-reset EMCY clears it";
  for (int k = 0; k < 20; ++k) fb = rig.tick(hold);
  EXPECT_EQ(fb.state, DriveState::SwitchOnDisabled);
  rig.drive.activate();
  for (int k = 0; k < 3; ++k) fb = rig.tick(hold);
  EXPECT_EQ(fb.state, DriveState::OperationEnabled);
}

TEST(CanLiftDrive, QuickStopHoldsPositionWithPowerOn) {
  LiftRig rig;
  rig.bring_up();
  devices::LiftSetpoint sp;
  for (int k = 0; k < 200; ++k) {
    sp.position_m = 1.0 + 0.1 * k * 1e-3;  // 0.1 m/s ramp up
    rig.tick(sp);
  }
  rig.drive.quick_stop();
  devices::LiftFeedback fb;
  for (int k = 0; k < 200; ++k) {
    sp.position_m += 1e-4;  // the setpoint keeps moving; the drive must not
    fb = rig.tick(sp);
  }
  EXPECT_EQ(fb.state, DriveState::QuickStopActive);
  EXPECT_TRUE(rig.axis.enabled());
  EXPECT_NEAR(fb.position_m, 1.02, 2e-3);
  EXPECT_LT(std::abs(fb.velocity_mps), 1e-3);
}

TEST(CanLiftDrive, DroppedTpdosLeaveTheFeedbackNotFresh) {
  LiftRig rig;
  rig.bring_up();
  devices::LiftSetpoint hold;
  hold.position_m = 1.0;
  devices::LiftFeedback fb;
  for (int k = 0; k < 5; ++k) fb = rig.tick(hold);
  ASSERT_TRUE(fb.fresh);
  const int64_t last_sample = fb.t_us;
  rig.node.set_drop_tpdo(true);
  for (int k = 0; k < 20; ++k) {
    fb = rig.tick(hold);
    if (k > 0) {
      EXPECT_FALSE(fb.fresh) << k;  // k = 0 may still read the TPDO sent before the switch
    }
  }
  EXPECT_LE(fb.t_us, last_sample + 1000) << "the sample time stays at the last TPDO: the supervisor sees it age";
  EXPECT_TRUE(fb.heartbeat_ok) << "only the process data is missing";
  rig.node.set_drop_tpdo(false);
  rig.tick(hold);
  EXPECT_TRUE(rig.tick(hold).fresh);
}

TEST(CanLiftDrive, WrongDlcTpdoIsCountedAndIgnored) {
  LiftRig rig;
  rig.bring_up();
  can::Frame bad;
  bad.id = 0x181;
  bad.len = 4;
  rig.node_port->send(bad);
  const devices::LiftFeedback fb = rig.drive.read();
  EXPECT_FALSE(fb.fresh);
  EXPECT_EQ(rig.drive.status().malformed_frames, 1u);
}

TEST(CanLiftDrive, HomingAndProfileMoveOnlyWithoutPatient) {
  LiftRig rig;
  rig.bring_up();
  EXPECT_THAT(error_of([&] { rig.drive.home(1.2, /*patient_attached=*/true); }),
              HasSubstr("lift (node 1): homing refused: profile position and homing run only with no patient attached"));
  EXPECT_THAT(error_of([&] { rig.drive.move_to(1.3, 0.1, true); }), HasSubstr("profile-position move refused"));
  EXPECT_THAT(error_of([&] { rig.drive.move_to(NAN, 0.1, false); }), HasSubstr("needs a finite position"));

  rig.drive.home(1.2, false);
  devices::LiftFeedback fb;
  devices::LiftSetpoint hold;
  hold.position_m = 1.2;
  for (int k = 0; k < 3; ++k) fb = rig.tick(hold);
  EXPECT_TRUE(fb.homed);
  EXPECT_NEAR(fb.position_m, 1.2, 2e-6) << "the drive reports the home position where it stood";

  rig.drive.move_to(1.35, 0.2, false);  // 0.15 m at 0.2 m/s: ~0.75 s
  EXPECT_EQ(rig.node.mode_display(), 8) << "back in CSP";
  hold.position_m = 1.35;
  for (int k = 0; k < 3; ++k) fb = rig.tick(hold);
  EXPECT_NEAR(fb.position_m, 1.35, 1e-4);
  EXPECT_EQ(fb.state, DriveState::OperationEnabled);
}

}  // namespace
}  // namespace bws::cia402
