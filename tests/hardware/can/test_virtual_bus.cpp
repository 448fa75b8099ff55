// In-process bus: fan-out, FIFO, overflow, bus-off, validation, seeded faults, threads.
#include "hardware/can/virtual_bus.hpp"

#include "core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <thread>

namespace bws::can {
namespace {

Frame frame(uint32_t id, uint8_t b0 = 0) {
  Frame f;
  f.id = id;
  f.len = 1;
  f.data[0] = b0;
  return f;
}

TEST(VirtualBus, EveryOtherEndpointReceivesInFifoOrderButNotTheSender) {
  SimClock clock(5'000'000);
  VirtualBus::Hub hub(&clock);
  auto a = hub.connect("a"), b = hub.connect("b"), c = hub.connect("c");
  EXPECT_EQ(hub.endpoints(), 3u);
  for (uint8_t i = 0; i < 5; ++i) ASSERT_TRUE(a->send(frame(0x100 + i, i)));
  ASSERT_TRUE(b->send(frame(0x200)));
  Frame f;
  for (auto* ep : {b.get(), c.get()}) {
    for (uint8_t i = 0; i < 5; ++i) {
      ASSERT_TRUE(ep->receive(f));
      EXPECT_EQ(f.id, 0x100u + i);
      EXPECT_EQ(f.data[0], i);
      EXPECT_EQ(f.t_us, 5000);  // stamped from the hub clock
    }
  }
  ASSERT_TRUE(c->receive(f));
  EXPECT_EQ(f.id, 0x200u);
  EXPECT_FALSE(b->receive(f));  // b does not hear itself
  ASSERT_TRUE(a->receive(f));
  EXPECT_EQ(f.id, 0x200u);
  EXPECT_FALSE(a->receive(f));
  EXPECT_EQ(a->counters().sent, 5u);
  EXPECT_EQ(c->counters().received, 6u);
  EXPECT_EQ(a->name(), "virtual:a");
}

// A gateway's hub (a live rig bridging a socket bus in): frames forwarded
// with their arrival stamp keep it; frames without one get the hub's clock.
TEST(VirtualBus, AGatewayHubKeepsTheStampsOfBridgedFrames) {
  SimClock clock(5'000'000);
  VirtualBus::Hub hub(&clock);
  auto gateway = hub.connect("gateway"), node = hub.connect("node");
  Frame bridged = frame(0x181);
  bridged.t_us = 1234;
  Frame got;
  ASSERT_TRUE(gateway->send(bridged));
  ASSERT_TRUE(node->receive(got));
  EXPECT_EQ(got.t_us, 5000) << "an ordinary hub stamps every delivery";
  hub.keep_sender_stamps(true);
  ASSERT_TRUE(gateway->send(bridged));
  ASSERT_TRUE(node->receive(got));
  EXPECT_EQ(got.t_us, 1234);
  ASSERT_TRUE(gateway->send(frame(0x182)));
  ASSERT_TRUE(node->receive(got));
  EXPECT_EQ(got.t_us, 5000);
}

TEST(VirtualBus, FullQueueDropsNewFramesAndCountsOverflow) {
  VirtualBus::Hub hub(nullptr, 4);
  auto tx = hub.connect("tx"), rx = hub.connect("rx");
  for (uint8_t i = 0; i < 10; ++i) ASSERT_TRUE(tx->send(frame(0x181, i)));  // sending never fails on overflow
  EXPECT_EQ(rx->queued(), 4u);
  EXPECT_EQ(rx->counters().overflows, 6u);
  Frame f;
  for (uint8_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(rx->receive(f));
    EXPECT_EQ(f.data[0], i);  // the oldest four survive
  }
  EXPECT_FALSE(rx->receive(f));
}

TEST(VirtualBus, BusOffEndpointCannotSendOrReceiveAndHubBusOffSilencesAll) {
  VirtualBus::Hub hub;
  auto a = hub.connect("a"), b = hub.connect("b");
  ASSERT_TRUE(a->send(frame(0x701)));
  b->set_bus_off(true);
  EXPECT_EQ(b->state(), BusState::BusOff);
  EXPECT_STREQ(bus_state_name(b->state()), "bus-off");
  Frame f;
  EXPECT_FALSE(b->receive(f));
  EXPECT_FALSE(b->send(frame(0x702)));
  ASSERT_TRUE(a->send(frame(0x701)));  // lost for b
  b->set_bus_off(false);
  EXPECT_FALSE(b->receive(f)) << "frames queued before or during bus-off are gone";
  hub.set_bus_off(true);
  EXPECT_FALSE(a->send(frame(0x701)));
  EXPECT_EQ(a->state(), BusState::BusOff);
  EXPECT_EQ(a->counters().send_refused, 1u);
  hub.set_bus_off(false);
  EXPECT_TRUE(a->send(frame(0x701)));
  EXPECT_TRUE(b->receive(f));
}

TEST(VirtualBus, MalformedFramesAreRefusedWithACountedReason) {
  VirtualBus::Hub hub;
  auto a = hub.connect("a"), b = hub.connect("b");
  Frame bad = frame(0x100);
  bad.len = 9;
  EXPECT_FALSE(a->send(bad));
  EXPECT_FALSE(a->send(frame(0x800)));
  Frame err = frame(0x40);
  err.flags = Frame::kError;
  EXPECT_FALSE(a->send(err));
  const FrameRejects r = a->rejects();
  EXPECT_EQ(r.count_of(FrameFault::LengthOver8), 1u);
  EXPECT_EQ(r.count_of(FrameFault::StandardIdOver11Bits), 1u);
  EXPECT_EQ(r.count_of(FrameFault::ErrorFrameOnSend), 1u);
  EXPECT_THAT(r.last_error(), ::testing::HasSubstr("error frames cannot be sent"));
  Frame f;
  EXPECT_FALSE(b->receive(f));
}

TEST(VirtualBus, SeededRandomFaultsAreReproducibleAndNearTheirRate) {
  const auto run = [](uint64_t seed) {
    VirtualBus::Hub hub(nullptr, 20000);
    auto a = hub.connect("a"), b = hub.connect("b");
    hub.set_random_faults(0.1, 0.05, seed);
    for (int i = 0; i < 10000; ++i) a->send(frame(0x181, 0x55));
    return b->counters();
  };
  const VirtualBusCounters x = run(7), y = run(7), z = run(8);
  EXPECT_EQ(x.dropped, y.dropped);
  EXPECT_EQ(x.corrupted, y.corrupted);
  EXPECT_NE(x.dropped, z.dropped);
  // Binomial(10000, 0.1): sd 30, so +-150 is 5 sigma.
  EXPECT_NEAR(static_cast<double>(x.dropped), 1000.0, 150.0);
  EXPECT_NEAR(static_cast<double>(x.corrupted), 450.0, 110.0);  // 0.05 of the 9000 not dropped
  VirtualBus::Hub hub;
  EXPECT_THROW(hub.set_random_faults(1.5, 0, 1), Error);
}

TEST(VirtualBus, CorruptionFlipsExactlyOneDataBit) {
  VirtualBus::Hub hub;
  auto a = hub.connect("a"), b = hub.connect("b");
  hub.set_random_faults(0.0, 1.0, 3);
  Frame f = frame(0x181, 0);
  f.len = 8;
  ASSERT_TRUE(a->send(f));
  Frame got;
  ASSERT_TRUE(b->receive(got));
  int flipped = 0;
  for (int i = 0; i < 8; ++i) flipped += __builtin_popcount(got.data[i]);
  EXPECT_EQ(flipped, 1);
}

TEST(VirtualBus, ThreadsSendAndReceiveEveryFrameExactlyOnce) {
  VirtualBus::Hub hub(nullptr, 1 << 15);
  auto tx = hub.connect("tx"), rx = hub.connect("rx");
  constexpr int kFrames = 20000;
  std::thread sender([&] {
    for (int i = 0; i < kFrames; ++i) {
      Frame f = frame(0x181);
      f.len = 4;
      for (int k = 0; k < 4; ++k) f.data[k] = static_cast<uint8_t>(i >> (8 * k));
      tx->send(f);
    }
  });
  int next = 0;
  Frame f;
  while (next < kFrames) {
    if (!rx->receive(f)) {
      std::this_thread::yield();
      continue;
    }
    const int v = f.data[0] | (f.data[1] << 8) | (f.data[2] << 16) | (f.data[3] << 24);
    ASSERT_EQ(v, next) << "frames arrive in order, none lost";
    ++next;
  }
  sender.join();
  EXPECT_EQ(rx->counters().overflows, 0u);
}

TEST(VirtualBus, EndpointsMayOutliveTheHub) {
  std::unique_ptr<VirtualBus> a;
  {
    VirtualBus::Hub hub;
    a = hub.connect("a");
  }
  EXPECT_TRUE(a->send(frame(0x100)));
  Frame f;
  EXPECT_FALSE(a->receive(f));
}

}  // namespace
}  // namespace bws::can
