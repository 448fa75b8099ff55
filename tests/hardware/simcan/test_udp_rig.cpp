// UdpRig against a DriveHost on a real UDP bridge on loopback, the drive
// side on its own thread as it would be in its own process: a whole session
// in lock-step, and the bounded waits that name the bus when the drive side
// is missing or goes quiet.
#include "hardware/can/udp_bus.hpp"
#include "hardware/simcan/can_rig.hpp"
#include "hardware/simcan/drive_host.hpp"
#include "hardware/simcan/udp_rig.hpp"
#include "session_fixture.hpp"
#include "udp_ports.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace bws {
namespace {

using ::testing::HasSubstr;

// The drive side on its own thread until stopped.
class DriveThread {
 public:
  explicit DriveThread(uint16_t base) : bus_(base, 1, 4), host_(bus_, DeviceConfig{}) {
    thread_ = std::thread([this] {
      while (!stop_)
        if (!host_.poll()) simcan::idle_pause();
    });
  }
  ~DriveThread() { stop(); }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  const simcan::DriveHost& host() const { return host_; }  // read only after stop()

 private:
  can::UdpBus bus_;
  simcan::DriveHost host_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

can::BusSpec engine_slot(uint16_t base) {
  can::BusSpec s;
  s.base_port = base;
  s.slot = 0;
  s.slots = 4;
  return s;
}

session::PlantSetup setup() {
  session::PlantSetup s;
  s.body_mass_kg = 70.0;
  s.standing_pelvis_m = 0.90;
  s.initial_lift_m = 1.35;
  return s;
}

TEST(UdpRig, LockStepSessionMatchesTheInProcessCanRig) {
  const uint16_t base = testing::udp_test_port(0);
  DriveThread drive(base);
  const auto over_udp = testing::run_constant_bws(simcan::udp_rig_factory(engine_slot(base)), 6.0);
  drive.stop();
  EXPECT_EQ(drive.host().sessions_started(), 1);
  EXPECT_EQ(drive.host().sessions_ended(), 1);
  EXPECT_EQ(drive.host().errors(), 0u);
  EXPECT_EQ(drive.host().steps(), 6000u);  // one plant step per control period, no more, no fewer
  const auto in_process = testing::run_constant_bws(simcan::make_can_rig, 6.0);
  EXPECT_EQ(over_udp.lift()["final_safety_state"], "normal");
  // Same drivers, same nodes, same plant: only the um / mN quantisation of the
  // pelvis path and the truth frames differs.
  EXPECT_NEAR(over_udp.lift()["true_force_error_rms_pct_bw"].get<double>(),
              in_process.lift()["true_force_error_rms_pct_bw"].get<double>(), 0.05);
}

TEST(UdpRig, NoDriveProcessIsABoundedErrorNamingTheBus) {
  const uint16_t base = testing::udp_test_port(1);
  simcan::UdpRigOptions o;
  o.setup_timeout_ms = 200;
  try {
    simcan::UdpRig rig(setup(), engine_slot(base), o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("no `bws sim-drive` answered on udp:" + std::to_string(base) + ":0/4 within 200 ms"));
    EXPECT_THAT(e.what(), HasSubstr("bws sim-drive --bus udp:" + std::to_string(base) + ":1:4"));
  }
}

TEST(UdpRig, ADriveProcessThatGoesQuietEndsTheStepWithAnErrorNamingTheBus) {
  const uint16_t base = testing::udp_test_port(2);
  DriveThread drive(base);
  simcan::UdpRigOptions o;
  o.step_timeout_ms = 200;
  simcan::UdpRig rig(setup(), engine_slot(base), o);
  rig.lift().configure();
  rig.lift().activate();
  EXPECT_NEAR(rig.lift().read().position_m, 1.35, 1e-6);
  rig.advance(1e-3);
  EXPECT_NEAR(rig.true_lift_position_m(), 1.35, 1e-6);
  drive.stop();
  try {
    rig.advance(1e-3);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("the drive process on udp:" + std::to_string(base) + ":0/4 did not acknowledge step"));
    EXPECT_THAT(e.what(), HasSubstr("within 200 ms"));
  }
}

TEST(UdpRig, FaultsCrossToTheDriveSideAndBusOffStaysLocal) {
  const uint16_t base = testing::udp_test_port(3);
  DriveThread drive(base);
  simcan::UdpRig rig(setup(), engine_slot(base));
  EXPECT_EQ(rig.fault_names(), simcan::can_rig_fault_names());
  rig.lift().configure();
  rig.lift().activate();
  rig.inject("lift_drive_fault");
  devices::LiftFeedback fb;
  for (int i = 0; i < 5; ++i) {
    fb = rig.lift().read();
    rig.lift().write({1.35, 0.0, 0.0});
    rig.advance(1e-3);
  }
  EXPECT_EQ(fb.state, devices::DriveState::Fault);
  rig.inject("bus_off");
  EXPECT_TRUE(rig.bus_off());
  for (int i = 0; i < 5; ++i) rig.advance(1e-3);  // the plant keeps stepping: lock-step is not on the CAN wire
  EXPECT_FALSE(rig.lift().read().fresh);
  try {
    rig.inject("lift_on_fire");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown plant fault 'lift_on_fire'"));
  }
}

}  // namespace
}  // namespace bws
