// Heartbeat consumer on simulated time.
#include "hardware/canopen/heartbeat_consumer.hpp"

#include "core/error.hpp"
#include "hardware/canopen/cob_id.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace bws::canopen {
namespace {

can::Frame heartbeat(uint8_t node, uint8_t state) {
  can::Frame f;
  f.id = heartbeat_cob_id(node);
  f.len = 1;
  f.data[0] = state;
  return f;
}

TEST(Heartbeat, LossIsDetectedJustAfterTheTimeoutAndClearedByTheNextHeartbeat) {
  HeartbeatConsumer hb;
  hb.watch(1, 100'000);
  hb.watch(2, 50'000);
  hb.arm(0);
  ASSERT_TRUE(hb.on_frame(heartbeat(1, 0x05), 10'000));
  ASSERT_TRUE(hb.on_frame(heartbeat(2, 0x7F), 10'000));
  EXPECT_EQ(hb.status(1).state, 0x05);
  EXPECT_EQ(hb.update(60'000), 0) << "exactly at the timeout is not yet late";
  EXPECT_EQ(hb.update(60'001), 1) << "node 2: 50 ms + 1 us since its heartbeat";
  EXPECT_TRUE(hb.lost(2));
  EXPECT_FALSE(hb.lost(1));
  EXPECT_EQ(hb.describe(2, 60'001), "node 2 heartbeat lost (none for 50 ms, timeout 50 ms)");
  EXPECT_EQ(hb.update(80'000), 0) << "a loss is reported once";
  EXPECT_EQ(hb.update(110'001), 1);
  EXPECT_TRUE(hb.any_lost());
  ASSERT_TRUE(hb.on_frame(heartbeat(2, 0x05), 120'000));
  EXPECT_FALSE(hb.lost(2));
  EXPECT_EQ(hb.describe(2, 120'000), "node 2 heartbeat ok (operational)");
  EXPECT_EQ(hb.status(2).losses, 1u);
}

TEST(Heartbeat, ANodeThatNeverSpeaksIsLostAfterArming) {
  SimClock clock(5'000'000'000);
  HeartbeatConsumer hb;
  hb.watch(3, 100'000);
  hb.arm(clock);
  clock.advance(100'000'000);
  EXPECT_EQ(hb.update(clock), 0);
  clock.advance(1'000);
  EXPECT_EQ(hb.update(clock), 1);
  EXPECT_EQ(hb.describe(3, clock.now_ns() / 1000), "node 3 heartbeat lost (never received, timeout 100 ms)");
}

TEST(Heartbeat, BootUpIsCountedAndForeignFramesIgnored) {
  HeartbeatConsumer hb;
  hb.watch(4, 100'000);
  hb.arm(0);
  EXPECT_TRUE(hb.on_frame(heartbeat(4, 0x00), 1));
  EXPECT_EQ(hb.status(4).boot_ups, 1u);
  EXPECT_FALSE(hb.on_frame(heartbeat(5, 0x05), 1)) << "node 5 is not watched";
  can::Frame sdo = heartbeat(4, 0x05);
  sdo.id = 0x584;
  EXPECT_FALSE(hb.on_frame(sdo, 1));
  can::Frame rtr = heartbeat(4, 0x05);
  rtr.flags = can::Frame::kRemote;
  EXPECT_FALSE(hb.on_frame(rtr, 1)) << "a node-guarding request is not a heartbeat";
  EXPECT_TRUE(hb.on_frame(heartbeat(4, 0x85), 2)) << "the guarding toggle bit is masked";
  EXPECT_EQ(hb.status(4).state, 0x05);
}

TEST(Heartbeat, ConfigurationErrorsNameTheNode) {
  HeartbeatConsumer hb;
  EXPECT_THAT([&] { hb.watch(0, 1000); }, ::testing::ThrowsMessage<Error>(::testing::HasSubstr("node id 0")));
  EXPECT_THAT([&] { hb.watch(7, 0); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("node 7: timeout must be > 0 us")));
}

}  // namespace
}  // namespace bws::canopen
