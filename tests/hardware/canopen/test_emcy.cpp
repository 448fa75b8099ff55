// EMCY decoding and code texts.
#include "hardware/canopen/emcy.hpp"

#include <gtest/gtest.h>

namespace bws::canopen {
namespace {

TEST(Emcy, DecodesCodeRegisterAndManufacturerBytes) {
  can::Frame f;
  f.id = 0x081;
  f.len = 8;
  const uint8_t bytes[8] = {0x10, 0x23, 0x03, 0xDE, 0xAD, 0xBE, 0xEF, 0x01};
  for (int i = 0; i < 8; ++i) f.data[i] = bytes[i];
  Emcy e;
  ASSERT_TRUE(decode_emcy(f, e));
  EXPECT_EQ(e.node, 1);
  EXPECT_EQ(e.code, 0x2310);
  EXPECT_EQ(e.error_register, 0x03);
  EXPECT_EQ(e.manufacturer[0], 0xDE);
  EXPECT_EQ(e.manufacturer[4], 0x01);
  EXPECT_EQ(describe_emcy(e),
            "EMCY node 1: 0x2310 continuous over-current, register 0x03 (generic, current), mfr DE AD BE EF 01");
  const can::Frame back = encode_emcy(e);
  EXPECT_EQ(back.id, 0x081u);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(back.data[i], bytes[i]);
}

TEST(Emcy, NotEmcyFramesAreRejected) {
  can::Frame f;
  f.id = 0x080;  // SYNC
  f.len = 8;
  Emcy e;
  EXPECT_FALSE(decode_emcy(f, e));
  f.id = 0x085;
  f.len = 4;
  EXPECT_FALSE(decode_emcy(f, e)) << "EMCY is always 8 bytes";
}

TEST(Emcy, CodeTextsExactThenByClass) {
  EXPECT_STREQ(emcy_code_text(0x0000), "error reset or no error");
  EXPECT_STREQ(emcy_code_text(0x2310), "continuous over-current");
  EXPECT_STREQ(emcy_code_text(0x3210), "DC-link over-voltage");
  EXPECT_STREQ(emcy_code_text(0x4310), "drive over-temperature");
  EXPECT_STREQ(emcy_code_text(0x8611), "following error");
  EXPECT_STREQ(emcy_code_text(0x8130), "life guard error or heartbeat error");
  EXPECT_STREQ(emcy_code_text(0x8140), "recovered from bus off");
  EXPECT_STREQ(emcy_code_text(0x5441), "power section");
  EXPECT_STREQ(emcy_code_text(0x2399), "current, device output side");
  EXPECT_STREQ(emcy_code_text(0x9876), "external error");
  EXPECT_STREQ(emcy_code_text(0xFF42), "device specific");
  EXPECT_EQ(error_register_text(0), "none");
  EXPECT_EQ(error_register_text(0x89), "generic, temperature, manufacturer");
}

}  // namespace
}  // namespace bws::canopen
