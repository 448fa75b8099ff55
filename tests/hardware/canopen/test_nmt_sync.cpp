// NMT master commands and the SYNC producer on the caller's tick.
#include "hardware/canopen/nmt.hpp"
#include "hardware/canopen/sync_producer.hpp"

#include "core/error.hpp"
#include "hardware/can/virtual_bus.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace bws::canopen {
namespace {

TEST(Nmt, CommandsAreTwoByteFramesOnCobIdZero) {
  can::VirtualBus::Hub hub;
  auto master = hub.connect("master"), node = hub.connect("node");
  NmtMaster nmt(*master);
  ASSERT_TRUE(nmt.start(1));
  ASSERT_TRUE(nmt.stop(2));
  ASSERT_TRUE(nmt.enter_pre_operational(0));
  ASSERT_TRUE(nmt.reset_node(3));
  ASSERT_TRUE(nmt.reset_communication(127));
  const uint8_t expect[5][2] = {{0x01, 1}, {0x02, 2}, {0x80, 0}, {0x81, 3}, {0x82, 127}};
  can::Frame f;
  for (const auto& e : expect) {
    ASSERT_TRUE(node->receive(f));
    EXPECT_EQ(f.id, 0u);
    EXPECT_EQ(f.len, 2);
    EXPECT_EQ(f.data[0], e[0]);
    EXPECT_EQ(f.data[1], e[1]);
  }
  EXPECT_FALSE(nmt.start(128));
  master->set_bus_off(true);
  EXPECT_FALSE(nmt.start(1));
  EXPECT_EQ(nmt.failed(), 2u);
  EXPECT_STREQ(nmt_state_name(0x7F), "pre-operational");
  EXPECT_EQ(nmt_state_name(0x33), nullptr);
}

TEST(Sync, SendsOnAbsoluteDeadlinesWithAWrappingCounter) {
  can::VirtualBus::Hub hub;
  auto master = hub.connect("master"), node = hub.connect("node");
  SyncProducer sync(*master, 1000, 3);
  int sent = 0;
  for (int64_t t = 0; t < 5000; t += 250) sent += sync.tick(t) ? 1 : 0;
  EXPECT_EQ(sent, 5);  // t = 0, 1000, 2000, 3000, 4000
  const uint8_t counters[5] = {1, 2, 3, 1, 2};
  can::Frame f;
  for (uint8_t c : counters) {
    ASSERT_TRUE(node->receive(f));
    EXPECT_EQ(f.id, 0x080u);
    ASSERT_EQ(f.len, 1);
    EXPECT_EQ(f.data[0], c);
  }
  // A tick 3.5 periods late sends one SYNC, counts the missed ones, and stays on the grid.
  EXPECT_TRUE(sync.tick(8500));
  EXPECT_EQ(sync.skipped(), 3u);
  EXPECT_FALSE(sync.tick(8999));
  EXPECT_TRUE(sync.tick(9000));
}

TEST(Sync, WithoutCounterTheFrameIsEmptyAndBadSettingsThrow) {
  can::VirtualBus::Hub hub;
  auto master = hub.connect("master"), node = hub.connect("node");
  SyncProducer sync(*master, 2000);
  ASSERT_TRUE(sync.tick(0));
  can::Frame f;
  ASSERT_TRUE(node->receive(f));
  EXPECT_EQ(f.len, 0);
  EXPECT_THAT([&] { SyncProducer s(*master, 0); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("period must be > 0 us, got 0")));
  EXPECT_THAT([&] { SyncProducer s(*master, 1000, 1); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("0 (no counter) or 2..240, got 1")));
}

}  // namespace
}  // namespace bws::canopen
