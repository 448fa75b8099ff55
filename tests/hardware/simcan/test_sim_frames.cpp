// The simulation-only frames of `bws sim-drive`: layouts round-trip, wrong
// kinds and lengths are refused, times unwrap across the 32-bit wrap.
#include "hardware/simcan/sim_frames.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bws::simcan {
namespace {

TEST(SimFrames, PelvisLayoutIsLittleEndianTimeThenHeight) {
  PelvisSample p;
  p.t_us = 0x01020304;
  p.height_um = -2;
  const can::Frame f = encode(p);
  EXPECT_EQ(f.id, 0x7F0u);
  ASSERT_EQ(f.len, 8);
  EXPECT_EQ(f.data[0], 0x04);
  EXPECT_EQ(f.data[3], 0x01);
  EXPECT_EQ(f.data[4], 0xFE);
  EXPECT_EQ(f.data[7], 0xFF);
  PelvisSample back;
  ASSERT_TRUE(decode(f, back));
  EXPECT_EQ(back.t_us, p.t_us);
  EXPECT_EQ(back.height_um, -2);
}

TEST(SimFrames, EveryKindRoundTrips) {
  StepRequest s{123456, 1000, 65535};
  StepRequest s2;
  ASSERT_TRUE(decode(encode(s), s2));
  EXPECT_EQ(s2.node_advance_us, 123456u);
  EXPECT_EQ(s2.plant_advance_us, 1000);
  EXPECT_EQ(s2.sequence, 65535);
  Truth t{-140000, 905000}, t2;
  ASSERT_TRUE(decode(encode(t), t2));
  EXPECT_EQ(t2.force_mn, -140000);
  EXPECT_EQ(t2.pelvis_um, 905000);
  Ack a{1350000, 7}, a2;
  ASSERT_TRUE(decode(encode(a), a2));
  EXPECT_EQ(a2.lift_um, 1350000);
  EXPECT_EQ(a2.sequence, 7);
  Body b{70500, 930000}, b2;
  ASSERT_TRUE(decode(encode(b), b2));
  EXPECT_EQ(b2.mass_g, 70500u);
  EXPECT_EQ(b2.standing_pelvis_um, 930000);
  uint64_t seed = 0;
  ASSERT_TRUE(decode_seed(encode_seed(0x0123456789ABCDEFULL), seed));
  EXPECT_EQ(seed, 0x0123456789ABCDEFULL);
  Start st{1400000, 0xDEADBEEF}, st2;
  ASSERT_TRUE(decode(encode(st), st2));
  EXPECT_EQ(st2.initial_lift_um, 1400000);
  EXPECT_EQ(st2.token, 0xDEADBEEFu);
  Ready r{42, 10}, r2;
  ASSERT_TRUE(decode(encode(r), r2));
  EXPECT_EQ(r2.token, 42u);
  EXPECT_EQ(r2.faults, 10);
  uint8_t index = 0;
  ASSERT_TRUE(decode_fault(encode_fault(9), index));
  EXPECT_EQ(index, 9);
  uint32_t token = 0;
  ASSERT_TRUE(decode_end(encode_end(77), token));
  EXPECT_EQ(token, 77u);
}

TEST(SimFrames, WrongKindLengthOrFlagsAreRefusedAndLeaveTheOutputAlone) {
  Truth t{1, 2};
  can::Frame f = encode(Truth{5, 6});
  f.len = 7;
  EXPECT_FALSE(decode(f, t));
  EXPECT_EQ(t.force_mn, 1);
  EXPECT_FALSE(decode(encode(Ack{3, 4}), t));  // an ACK is not a TRUTH
  can::Frame ext = encode(Truth{5, 6});
  ext.flags = can::Frame::kExtended;
  EXPECT_FALSE(is_sim_frame(ext));
  EXPECT_FALSE(decode(ext, t));
  can::Frame cano;
  cano.id = 0x181;  // a TPDO
  EXPECT_FALSE(is_sim_frame(cano));
  cano.id = 0x7FA;
  EXPECT_FALSE(is_sim_frame(cano));
}

TEST(SimFrames, UnitsRoundAndSaturate) {
  EXPECT_EQ(to_um(0.9000004), 900000);
  EXPECT_EQ(to_um(-0.0000006), -1);
  EXPECT_EQ(to_mn(137.3), 137300);
  EXPECT_EQ(to_mn(1e12), 2147483647);
  EXPECT_EQ(to_mn(std::nan("")), 0);
}

TEST(SimFrames, TimeUnwrapsAcrossTheThirtyTwoBitWrap) {
  const int64_t before = (int64_t(1) << 32) - 5000;  // 71.6 min into a session
  const int64_t after = before + 10000;              // next 100 Hz sample
  EXPECT_EQ(unwrap_us(static_cast<uint32_t>(after), before), after);
  EXPECT_EQ(unwrap_us(static_cast<uint32_t>(20000), 10000), 20000);
}

}  // namespace
}  // namespace bws::simcan
