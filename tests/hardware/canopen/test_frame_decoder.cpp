// One decoded line per frame type.
#include "hardware/canopen/frame_decoder.hpp"

#include <gtest/gtest.h>
#include <linux/can/error.h>

#include <initializer_list>

namespace bws::canopen {
namespace {

can::Frame f(uint32_t id, std::initializer_list<uint8_t> bytes, uint8_t flags = 0) {
  can::Frame fr;
  fr.id = id;
  fr.flags = flags;
  for (uint8_t b : bytes) fr.data[fr.len++] = b;
  return fr;
}

TEST(FrameDecoder, NmtSyncTimeLss) {
  EXPECT_EQ(describe_frame(f(0x000, {0x01, 0x01})), "NMT start -> node 1");
  EXPECT_EQ(describe_frame(f(0x000, {0x82, 0x00})), "NMT reset communication -> all nodes");
  EXPECT_EQ(describe_frame(f(0x000, {0x80, 0x05})), "NMT enter pre-operational -> node 5");
  EXPECT_EQ(describe_frame(f(0x000, {0x33, 0x05})), "NMT unknown command 0x33 -> node 5");
  EXPECT_EQ(describe_frame(f(0x000, {0x01})), "NMT malformed (1 bytes, expected 2)");
  EXPECT_EQ(describe_frame(f(0x080, {})), "SYNC");
  EXPECT_EQ(describe_frame(f(0x080, {7})), "SYNC counter 7");
  EXPECT_EQ(describe_frame(f(0x100, {1, 2, 3, 4, 5, 6})), "TIME stamp");
  EXPECT_EQ(describe_frame(f(0x7E5, {0x04, 1})), "LSS master request");
}

TEST(FrameDecoder, EmcyPdoHeartbeat) {
  EXPECT_EQ(describe_frame(f(0x082, {0x11, 0x86, 0x20, 0, 0, 0, 0, 0})),
            "EMCY node 2: 0x8611 following error, register 0x20 (device profile), mfr 00 00 00 00 00");
  EXPECT_EQ(describe_frame(f(0x082, {0x11, 0x86})), "EMCY node 2 malformed (2 bytes, expected 8)");
  EXPECT_EQ(describe_frame(f(0x181, {1, 2, 3, 4})), "TPDO1 node 1 (4 bytes)");
  EXPECT_EQ(describe_frame(f(0x301, {1, 2})), "RPDO2 node 1 (2 bytes)");
  EXPECT_EQ(describe_frame(f(0x4A3, {1})), "TPDO4 node 35 (1 bytes)");
  EXPECT_EQ(describe_frame(f(0x281, {}, can::Frame::kRemote)), "remote request TPDO2 node 1");
  EXPECT_EQ(describe_frame(f(0x701, {0x05})), "heartbeat node 1: operational");
  EXPECT_EQ(describe_frame(f(0x703, {0x7F})), "heartbeat node 3: pre-operational");
  EXPECT_EQ(describe_frame(f(0x703, {0x04})), "heartbeat node 3: stopped");
  EXPECT_EQ(describe_frame(f(0x710, {0x00})), "boot-up node 16");
  EXPECT_EQ(describe_frame(f(0x701, {0x42})), "heartbeat node 1: unknown state 0x42");
  EXPECT_EQ(describe_frame(f(0x701, {}, can::Frame::kRemote)), "node guarding request node 1");
}

TEST(FrameDecoder, SdoRequestsAndResponses) {
  EXPECT_EQ(describe_frame(f(0x601, {0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0})), "SDO upload request node 1 0x6041:00");
  EXPECT_EQ(describe_frame(f(0x581, {0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0, 0})),
            "SDO upload response node 1 0x6041:00 expedited 2 bytes = 0x0237 (567)");
  EXPECT_EQ(describe_frame(f(0x601, {0x2B, 0x40, 0x60, 0x00, 0x0F, 0x00, 0, 0})),
            "SDO download request node 1 0x6040:00 expedited 2 bytes = 0x000F (15)");
  EXPECT_EQ(describe_frame(f(0x581, {0x60, 0x40, 0x60, 0x00, 0, 0, 0, 0})), "SDO download response node 1 0x6040:00 ok");
  EXPECT_EQ(describe_frame(f(0x581, {0x41, 0x08, 0x10, 0x00, 40, 0, 0, 0})),
            "SDO upload response node 1 0x1008:00 segmented, 40 bytes");
  EXPECT_EQ(describe_frame(f(0x601, {0x70, 0, 0, 0, 0, 0, 0, 0})), "SDO upload segment request node 1 toggle 1");
  EXPECT_EQ(describe_frame(f(0x581, {0x05, 'r', 'e', 'v', ' ', '2', 0, 0})),
            "SDO upload segment node 1 toggle 0, 5 bytes, last");
  EXPECT_EQ(describe_frame(f(0x601, {0x10, 1, 2, 3, 4, 5, 6, 7})), "SDO download segment node 1 toggle 1, 7 bytes");
  EXPECT_EQ(describe_frame(f(0x581, {0x30, 0, 0, 0, 0, 0, 0, 0})), "SDO download segment response node 1 toggle 1");
  EXPECT_EQ(describe_frame(f(0x581, {0x80, 0x41, 0x60, 0x00, 0x00, 0x00, 0x02, 0x06})),
            "SDO abort by node 1 0x6041:00: 0x06020000 object does not exist in the object dictionary");
  EXPECT_EQ(describe_frame(f(0x601, {0x80, 0x41, 0x60, 0x00, 0x00, 0x00, 0x04, 0x05})),
            "SDO abort by client to node 1 0x6041:00: 0x05040000 SDO protocol timed out");
  EXPECT_EQ(describe_frame(f(0x601, {0x40, 0x41})), "SDO request node 1 malformed (2 bytes, expected 8)");
  EXPECT_EQ(describe_frame(f(0x601, {0xC0, 0, 0, 0, 0, 0, 0, 0})), "SDO block transfer request (ccs 6) node 1");
}

TEST(FrameDecoder, ForeignAndErrorFrames) {
  EXPECT_EQ(describe_frame(f(0x12345678, {1}, can::Frame::kExtended)), "extended id 0x12345678 (not CANopen)");
  EXPECT_EQ(describe_frame(f(0x7F0, {1})), "unknown COB-ID 0x7F0");
  EXPECT_EQ(describe_frame(f(0x180, {1})), "unknown COB-ID 0x180") << "node id 0 is not a TPDO";
  can::Frame err = f(CAN_ERR_BUSOFF | CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 0, 0}, can::Frame::kError);
  EXPECT_EQ(describe_frame(err), "error frame: controller bus-off (error passive)");
}

TEST(FrameDecoder, TraceLineHasTimeIdBytesAndMeaning) {
  can::Frame fr = f(0x701, {0x05});
  fr.t_us = 1'234'567;
  EXPECT_EQ(trace_line(fr),
            "    1.234567       701  [1]  05                       heartbeat node 1: operational");
  can::Frame ext = f(0x1ABCDE, {0xAA, 0xBB}, can::Frame::kExtended);
  EXPECT_EQ(trace_line(ext),
            "    0.000000  001ABCDE  [2]  AA BB                    extended id 0x001ABCDE (not CANopen)");
}

}  // namespace
}  // namespace bws::canopen
