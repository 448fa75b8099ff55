// Frame validation and the 16-byte SocketCAN layout shared by the back-ends.
#include "hardware/can/frame_check.hpp"
#include "hardware/can/socketcan_frame.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/can.h>

#include <cstring>

namespace bws::can {
namespace {

using ::testing::HasSubstr;

Frame make(uint32_t id, uint8_t len, uint8_t flags = 0) {
  Frame f;
  f.id = id;
  f.len = len;
  f.flags = flags;
  for (uint8_t i = 0; i < 8; ++i) f.data[i] = static_cast<uint8_t>(0xA0 + i);
  return f;
}

TEST(FrameCheck, AcceptsValidFramesAndNamesEachFault) {
  EXPECT_EQ(check_frame(make(0x7FF, 8)), FrameFault::None);
  EXPECT_EQ(check_frame(make(0x1FFFFFFF, 0, Frame::kExtended)), FrameFault::None);
  EXPECT_EQ(check_frame(make(0x123, 0, Frame::kRemote)), FrameFault::None);
  EXPECT_EQ(check_frame(make(0x123, 9)), FrameFault::LengthOver8);
  EXPECT_EQ(check_frame(make(0x800, 1)), FrameFault::StandardIdOver11Bits);
  EXPECT_EQ(check_frame(make(0x20000000, 1, Frame::kExtended)), FrameFault::ExtendedIdOver29Bits);
  EXPECT_EQ(check_frame(make(0x100, 1, 0x40)), FrameFault::UnknownFlags);
  EXPECT_EQ(check_frame(make(0x40, 8, Frame::kError)), FrameFault::None);
  EXPECT_EQ(check_outgoing(make(0x40, 8, Frame::kError)), FrameFault::ErrorFrameOnSend);
}

TEST(FrameCheck, RejectsCountPerReasonAndKeepTheLastValue) {
  FrameRejects r;
  EXPECT_EQ(r.last_error(), "");
  r.count(FrameFault::LengthOver8, 9);
  r.count(FrameFault::WrongDatagramSize, 5);
  r.count(FrameFault::WrongDatagramSize, 17);
  EXPECT_EQ(r.total(), 3u);
  EXPECT_EQ(r.count_of(FrameFault::WrongDatagramSize), 2u);
  EXPECT_EQ(r.count_of(FrameFault::LengthOver8), 1u);
  EXPECT_EQ(r.last_error(), "datagram is not a 16-byte SocketCAN frame (17 bytes)");
  r.count(FrameFault::LengthOver8, 12);
  EXPECT_EQ(r.last_error(), "data length code above 8 (dlc 12)");
}

TEST(SocketCanLayout, MatchesStructCanFrameByteForByte) {
  const Frame f = make(0x1ABCDE, 3, Frame::kExtended | Frame::kRemote);
  uint8_t wire[kSocketCanFrameSize];
  encode_socketcan(f, wire);
  struct can_frame cf;
  std::memcpy(&cf, wire, sizeof cf);
  EXPECT_EQ(cf.can_id, 0x1ABCDEu | CAN_EFF_FLAG | CAN_RTR_FLAG);
  EXPECT_EQ(cf.can_dlc, 3);
  EXPECT_EQ(wire[4], 3);  // dlc at offset 4, then 3 pad bytes, data at 8
  EXPECT_EQ(wire[8], 0xA0);
  EXPECT_EQ(wire[10], 0xA2);
  EXPECT_EQ(wire[11], 0);  // bytes beyond len are zero on the wire

  Frame back;
  ASSERT_EQ(decode_socketcan(wire, back), FrameFault::None);
  EXPECT_EQ(back.id, 0x1ABCDEu);
  EXPECT_EQ(back.flags, Frame::kExtended | Frame::kRemote);
  EXPECT_EQ(back.len, 3);
  EXPECT_EQ(back.data[2], 0xA2);
}

TEST(SocketCanLayout, DecodeRefusesDlcNineAndStandardIdsOver11Bits) {
  struct can_frame cf;
  std::memset(&cf, 0, sizeof cf);
  cf.can_id = 0x123;
  cf.can_dlc = 9;
  uint8_t wire[kSocketCanFrameSize];
  std::memcpy(wire, &cf, sizeof cf);
  Frame f;
  EXPECT_EQ(decode_socketcan(wire, f), FrameFault::LengthOver8);
  cf.can_dlc = 1;
  cf.can_id = 0x1234;  // no EFF flag: not a valid 11-bit id
  std::memcpy(wire, &cf, sizeof cf);
  EXPECT_EQ(decode_socketcan(wire, f), FrameFault::StandardIdOver11Bits);
}

}  // namespace
}  // namespace bws::can
