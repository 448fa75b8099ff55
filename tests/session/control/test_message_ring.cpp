// The capture ring: FIFO order, drop-and-count when full (real time), wait
// when full (simulated time), oversize refusal, and no heap allocation on push.
#include "session/control/message_ring.hpp"
#include "core/error.hpp"
#include "support/counting_allocator.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace bws::control {
namespace {

gait_event_t event(int64_t utime, int index) {
  gait_event_t e{};
  e.utime = utime;
  e.cycle_index = index;
  e.t_s = static_cast<double>(utime) * 1e-6;
  return e;
}

gait_event_t decode_event(const MessageRing::View& v) {
  gait_event_t e;
  EXPECT_EQ(v.channel, channel_of<gait_event_t>::index);
  EXPECT_EQ(e.decode(v.data, 0, v.size), v.size);
  return e;
}

TEST(MessageRing, DeliversInOrderWithTheirChannelAndTime) {
  MessageRing ring(8, 4096, MessageRing::WhenFull::Drop);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(ring.push(event(1000 * i, i)));
  treadmill_t t{};
  t.utime = 7000;
  t.actual_speed_mps = 1.25;
  ASSERT_TRUE(ring.push(t));
  MessageRing::View v;
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(ring.peek(v));
    EXPECT_EQ(v.utime, 1000 * i);
    EXPECT_EQ(decode_event(v).cycle_index, i);
    ring.release();
  }
  ASSERT_TRUE(ring.peek(v));
  EXPECT_EQ(v.channel, channel_of<treadmill_t>::index);
  treadmill_t back;
  ASSERT_EQ(back.decode(v.data, 0, v.size), v.size);
  EXPECT_EQ(back.actual_speed_mps, 1.25);
  ring.release();
  EXPECT_FALSE(ring.peek(v));
  EXPECT_EQ(ring.dropped(), 0);
  EXPECT_EQ(ring.high_water(), 6);
}

TEST(MessageRing, RealTimeProducerDropsAndCountsWhenFull) {
  MessageRing ring(4, 4096, MessageRing::WhenFull::Drop);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.push(event(i, i)));
  EXPECT_FALSE(ring.push(event(9, 9)));
  EXPECT_FALSE(ring.push(event(10, 10)));
  EXPECT_EQ(ring.dropped(), 2);
  MessageRing::View v;
  ASSERT_TRUE(ring.peek(v));
  EXPECT_EQ(decode_event(v).cycle_index, 0);  // the oldest survive, the newest were dropped
  ring.release();
  EXPECT_TRUE(ring.push(event(11, 11)));       // space again
  EXPECT_EQ(ring.in_use(), 4);
}

TEST(MessageRing, SimulatedTimeProducerWaitsInsteadOfDropping) {
  MessageRing ring(4, 4096, MessageRing::WhenFull::Wait);
  constexpr int kN = 5000;
  std::thread consumer([&] {
    MessageRing::View v;
    int expected = 0;
    while (expected < kN) {
      if (!ring.peek(v)) continue;
      gait_event_t e;
      e.decode(v.data, 0, v.size);
      EXPECT_EQ(e.cycle_index, expected);
      ++expected;
      ring.release();
    }
  });
  for (int i = 0; i < kN; ++i) ring.push(event(i, i));
  consumer.join();
  EXPECT_EQ(ring.dropped(), 0);
  EXPECT_EQ(ring.pushed(), kN);
}

TEST(MessageRing, RefusesMessagesLargerThanASlot) {
  MessageRing ring(4, 128, MessageRing::WhenFull::Wait);
  gait_cycle_t big{};  // 200 doubles: far over 128 bytes
  EXPECT_FALSE(ring.push(big));
  EXPECT_EQ(ring.dropped(), 1);
  EXPECT_TRUE(ring.push(event(1, 1)));
}

TEST(MessageRing, EveryMessageTypeFitsTheDefaultSlot) {
  // The loop sizes its slots from the largest type; strings add their length.
  EXPECT_GT(MessageRing::largest_fixed_message(), static_cast<int>(sizeof(double) * 200));
  EXPECT_LT(MessageRing::largest_fixed_message(), 4096 - 512);
}

TEST(MessageRing, ConstructionRefusesUselessSizes) {
  try {
    MessageRing ring(1, 4096, MessageRing::WhenFull::Drop);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "message ring capacity must be at least 2 slots, got 1");
  }
}

TEST(MessageRing, PushAllocatesNothing) {
  MessageRing ring(64, 4096, MessageRing::WhenFull::Drop);
  protocol_event_t p{};
  p.phase = "warm-up at 0.8 m/s with constant BWS";  // longer than the small-string buffer
  p.text = "phase started";
  gait_cycle_t c{};
  lift_command_t l{};
  const long before = test::g_allocations.load();
  MessageRing::View v;
  for (int i = 0; i < 1000; ++i) {
    p.utime = c.utime = l.utime = i;
    ring.push(p);
    ring.push(c);
    ring.push(l);
    while (ring.peek(v)) ring.release();
  }
  EXPECT_EQ(test::g_allocations.load() - before, 0);
  auto probe = std::make_unique<int>(1);  // the counter works
  EXPECT_GT(test::g_allocations.load(), before);
}

}  // namespace
}  // namespace bws::control
