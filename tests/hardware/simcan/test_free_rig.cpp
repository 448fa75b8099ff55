// The free-running simulated rig of `bws sim-rig` (hardware/simcan/free_rig.hpp):
// its five IMU streams reach an engine's receiver whole, the walker stands
// until the belt moves and then walks at the belt's speed, and it ignores
// simulation-only frames.
#include "hardware/devices/imu_can_receiver.hpp"
#include "hardware/simcan/free_rig.hpp"
#include "hardware/simcan/sim_frames.hpp"

#include <gtest/gtest.h>


namespace bws::simcan {
namespace {

TEST(FreeRig, ItsImuStreamsReachAReceiverWholeWhileTheWalkerStands) {
  can::VirtualBus::Hub wire;
  auto rig_port = wire.connect("rig"), engine_port = wire.connect("engine");
  FreeRigOptions o;
  FreeRig rig(*rig_port, o);
  devices::ImuCanReceiver rx(*engine_port, devices::ImuReceiverConfig{});
  long ticks = 0, stale = 0;
  for (int64_t t = FreeRig::kStepUs; t <= 20'000'000; t += FreeRig::kStepUs) {
    rig.step(t);
    devices::ImuTick k;
    while (rx.poll(t + 3000, k)) {  // the engine's clock 3 ms ahead of the rig's
      if (k.frame.t_s < 2.0) continue;  // clock alignment settles
      ++ticks;
      for (int i = 0; i < kNumSegments; ++i) stale += !k.frame.valid[i];
    }
  }
  for (int i = 0; i < kNumSegments; ++i) {
    const auto& st = rx.stats(static_cast<Segment>(i));
    EXPECT_EQ(st.samples, 2000u) << i;  // 100 Hz for 20 s
    EXPECT_EQ(st.dropped + st.late + st.clock_jumps + st.unpaired, 0u) << i;
  }
  EXPECT_GT(ticks, 1790);
  EXPECT_LT(stale, ticks * kNumSegments / 1000) << ticks;
  EXPECT_FALSE(rig.walking());
}

TEST(FreeRig, IgnoresSimulationOnlyFramesAndNeverAnswersThem) {
  can::VirtualBus::Hub wire;
  auto rig_port = wire.connect("rig"), engine_port = wire.connect("engine");
  FreeRig rig(*rig_port, FreeRigOptions{});
  // A lock-step engine's STEP, as `bws simulate --drive udp` would send to sim-drive.
  StepRequest step;
  step.sequence = 1;
  step.node_advance_us = 1000;
  step.plant_advance_us = 1000;
  ASSERT_TRUE(engine_port->send(encode(step)));
  for (int64_t t = FreeRig::kStepUs; t <= 100'000; t += FreeRig::kStepUs) rig.step(t);
  EXPECT_EQ(rig.sim_frames_ignored(), 1u);
  can::Frame f;
  while (engine_port->receive(f)) EXPECT_FALSE(is_sim_frame(f)) << "0x" << std::hex << f.id;
}

}  // namespace
}  // namespace bws::simcan
