// CanRig: the real CANopen master drivers against the simulated plant's
// nodes on an in-process bus, in whole sessions and device by device.
#include "bws/harness_force_t.hpp"
#include "hardware/sim/lift_axis.hpp"
#include "hardware/sim/sim_rig.hpp"
#include "hardware/simcan/can_rig.hpp"
#include "session_fixture.hpp"
#include "support/plant_devices.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

namespace bws {
namespace {

using ::testing::HasSubstr;

session::PlantSetup reference_setup() {
  session::PlantSetup s;
  s.body_mass_kg = 70.0;
  s.standing_pelvis_m = 0.90;
  s.initial_lift_m = 1.35;
  s.seed = 5;
  return s;
}

using test::start_devices;

TEST(CanRig, ConstantBwsSessionReachesWalkingWithForceNearSupportShareOfBodyWeight) {
  const auto run = testing::run_constant_bws(simcan::make_can_rig, 8.0);
  const auto j = run.lift();
  EXPECT_EQ(j["final_safety_state"], "normal");
  EXPECT_EQ(run.summary.outcome, "completed");
  // The walker took steps, and the scoring window (normal walking, no plan) was reached.
  EXPECT_GE(run.summary.cycles[0] + run.summary.cycles[1], 4);
  ASSERT_TRUE(j["true_force_error_rms_pct_bw"].is_number());
  // Within 6 % of body weight RMS of r m g (the reference plant over SimRig gives ~4 %).
  EXPECT_LT(j["true_force_error_rms_pct_bw"].get<double>(), 6.0);
  const double r_m_g = 0.2 * 70.0 * testing::kGravity;  // walker default mass 70 kg
  EXPECT_GT(j["min_harness_force_walking_n"].get<double>(), 0.5 * r_m_g);
}

// Over CAN the loop sees the lift and the load cell one control period later
// (the state the nodes sample at SYNC, read at the next tick), so it may track
// a little worse than on the direct rig, but not by more than 2 % of body weight.
TEST(CanRig, TracksNearlyAsWellAsTheDirectRig) {
  const auto over_can = testing::run_constant_bws(simcan::make_can_rig, 8.0);
  const auto direct = testing::run_constant_bws(sim::make_sim_rig, 8.0);
  const double can_err = over_can.lift()["true_force_error_rms_pct_bw"].get<double>();
  const double direct_err = direct.lift()["true_force_error_rms_pct_bw"].get<double>();
  EXPECT_NEAR(can_err, direct_err, 2.0);
}

TEST(CanRig, BusOffEndsTheSessionInStop) {
  const auto run = testing::run_constant_bws(simcan::make_can_rig, 7.0, {"bus_off@5"});
  EXPECT_EQ(run.lift()["final_safety_state"], "stop");
  EXPECT_EQ(run.lift()["faults"], nlohmann::json::array({"bus_off"}));
}

TEST(CanRig, LostLiftHeartbeatHolds) {
  const auto run = testing::run_constant_bws(simcan::make_can_rig, 7.0, {"lift_heartbeat_lost@5"});
  EXPECT_EQ(run.lift()["final_safety_state"], "hold");
  // Hold keeps the subject: the lift did not drop and the harness stayed loaded.
  EXPECT_LT(run.lift()["lift_drop_after_fault_mm"].get<double>(), 1.0);
  EXPECT_GT(run.lift()["min_force_after_fault_n"].get<double>(), 20.0);
}

TEST(CanRig, OffersTheDirectRigsFaultsPlusBusOff) {
  const auto setup = reference_setup();
  std::vector<std::string> expected = sim::make_sim_rig(setup)->fault_names();
  expected.push_back("bus_off");
  EXPECT_EQ(simcan::make_can_rig(setup)->fault_names(), expected);
}

TEST(CanRig, UnknownFaultIsRefusedByName) {
  auto rig = simcan::make_can_rig(reference_setup());
  try {
    rig->inject("lift_on_fire");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown plant fault 'lift_on_fire'"));
  }
}

TEST(CanRig, StartsFromTheLiftPositionTheDriveReports) {
  auto rig = simcan::make_can_rig(reference_setup());
  start_devices(*rig);
  EXPECT_EQ(rig->lift().lifecycle(), devices::Lifecycle::Active);
  const devices::LiftFeedback fb = rig->lift().read();
  EXPECT_TRUE(fb.fresh);
  EXPECT_NEAR(fb.position_m, 1.35, 1e-6);  // 1 increment = 1 um
  EXPECT_EQ(fb.state, devices::DriveState::OperationEnabled);
  EXPECT_TRUE(fb.heartbeat_ok);
  EXPECT_TRUE(rig->treadmill().read().heartbeat_ok);
}

TEST(CanRig, LiftDriveFaultArrivesAsEmcyAndFaultState) {
  auto rig = simcan::make_can_rig(reference_setup());
  start_devices(*rig);
  rig->inject("lift_drive_fault");
  devices::LiftFeedback fb;
  for (int i = 0; i < 5; ++i) {
    fb = rig->lift().read();
    rig->lift().write({1.35, 0.0, 0.0});
    rig->advance(1e-3);
  }
  EXPECT_EQ(fb.state, devices::DriveState::Fault);
  EXPECT_EQ(fb.error_code, sim::kFaultOverCurrent);
}

TEST(CanRig, LiftDropoutWithholdsTpdosForOneSecondThenRecovers) {
  auto rig = simcan::make_can_rig(reference_setup());
  start_devices(*rig);
  rig->inject("lift_dropout");
  int fresh = 0;
  for (int i = 0; i < 1000; ++i) {
    fresh += rig->lift().read().fresh ? 1 : 0;
    rig->lift().write({1.35, 0.0, 0.0});
    rig->advance(1e-3);
  }
  EXPECT_LE(fresh, 1);  // at most the TPDO already on the wire when the fault came
  for (int i = 0; i < 5; ++i) {
    rig->lift().read();
    rig->lift().write({1.35, 0.0, 0.0});
    rig->advance(1e-3);
  }
  EXPECT_TRUE(rig->lift().read().fresh);
}

TEST(CanRig, LoadCellReadingsCrossTheBusWithTheirStatus) {
  auto rig = simcan::make_can_rig(reference_setup());
  start_devices(*rig);
  devices::ForceReading r;
  for (int i = 0; i < 20; ++i) {
    rig->advance(1e-3);
    r = rig->load_cell().read();
  }
  EXPECT_EQ(r.status, 0);
  EXPECT_NEAR(r.force_n, rig->true_harness_force_n(), 5.0);  // load-cell noise and one period of latency
  rig->inject("load_cell_nan");
  for (int i = 0; i < 5; ++i) {
    rig->advance(1e-3);
    r = rig->load_cell().read();
  }
  EXPECT_NE(r.status & harness_force_t::STATUS_NAN, 0);
}

TEST(CanRig, BusOffIsReportedAndSilencesTheDrives) {
  auto rig = simcan::make_can_rig(reference_setup());
  start_devices(*rig);
  EXPECT_FALSE(rig->bus_off());
  rig->inject("bus_off");
  EXPECT_TRUE(rig->bus_off());
  devices::LiftFeedback fb;
  for (int i = 0; i < 150; ++i) {
    fb = rig->lift().read();
    rig->lift().write({1.35, 0.0, 0.0});
    rig->advance(1e-3);
  }
  EXPECT_FALSE(fb.fresh);
  EXPECT_FALSE(fb.heartbeat_ok);  // 100 ms consumer timeout passed with no heartbeat
}

}  // namespace
}  // namespace bws
