// SDO client against the SDO server over the virtual bus: expedited and
// segmented transfers in both directions.
#include "sdo_fixture.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace bws::canopen {
namespace {

using testing::kDeviceName;
using testing::SdoBench;

TEST(Sdo, ExpeditedUploadOfEachIntegerSize) {
  SdoBench b;
  EXPECT_EQ(b.client.upload_unsigned(0x6041, 0), 0x0237u);
  EXPECT_EQ(b.client.upload_unsigned(0x1000, 0), 0x00020192u);
  EXPECT_EQ(b.client.upload_signed(0x6060, 0), 8);
  EXPECT_EQ(b.client.upload_signed(0x607A, 0), -123456);
  EXPECT_EQ(b.client.upload(0x6041, 0).size(), 2u) << "the server's size indication is honoured";
}

TEST(Sdo, ExpeditedDownloadIsStoredInTheDictionary) {
  SdoBench b;
  b.client.download_integer(0x6040, 0, 0x000F, 2);
  EXPECT_EQ(b.od.get_int(0x6040, 0), 0x000F);
  b.client.download_integer(0x607A, 0, -42, 4);
  EXPECT_EQ(b.od.get_int(0x607A, 0), -42);
  b.client.download_integer(0x6060, 0, -1, 1);
  EXPECT_EQ(b.od.get_int(0x6060, 0), -1);
  EXPECT_EQ(b.client.transfers(), 3u);
}

TEST(Sdo, SegmentedUploadOfA40ByteString) {
  SdoBench b;
  ASSERT_EQ(kDeviceName.size(), 40u);
  EXPECT_EQ(b.client.upload_string(0x1008, 0), kDeviceName);
  EXPECT_EQ(b.server.aborts_sent(), 0u);
  // initiate + 6 segments (5 x 7 + 5 bytes)
  EXPECT_EQ(b.server.requests(), 7u);
}

TEST(Sdo, SegmentedDownloadOfA40ByteStringThenReadBack) {
  SdoBench b;
  const std::string text = "session 2026-12-12, subject P07, trial 3";
  ASSERT_EQ(text.size(), 40u);
  b.client.download(0x2000, 1, std::vector<uint8_t>(text.begin(), text.end()));
  EXPECT_EQ(b.od.get_bytes(0x2000, 1), text);
  EXPECT_EQ(b.client.upload_string(0x2000, 1), text);
}

TEST(Sdo, SegmentBoundariesAndEmptyObjects) {
  SdoBench b;
  for (size_t n : {0u, 5u, 7u, 8u, 14u, 15u, 64u}) {
    std::vector<uint8_t> data(n);
    for (size_t i = 0; i < n; ++i) data[i] = static_cast<uint8_t>(i * 7 + 1);
    b.client.download(0x2000, 1, data);
    EXPECT_EQ(b.client.upload(0x2000, 1), data) << n << " bytes";
  }
}

TEST(Sdo, WriteHookSeesTheValueAndCanRefuseIt) {
  SdoBench b;
  std::vector<uint8_t> seen;
  b.od.on_write(0x6040, 0, [&](uint16_t, uint8_t, const std::vector<uint8_t>& v) -> uint32_t {
    seen = v;
    return v[0] == 0x80 ? abort_code::kDeviceState : 0;
  });
  b.client.download_integer(0x6040, 0, 0x0006, 2);
  EXPECT_EQ(seen, (std::vector<uint8_t>{0x06, 0x00}));
  try {
    b.client.download_integer(0x6040, 0, 0x0080, 2);
    FAIL() << "the hook refuses 0x80";
  } catch (const SdoAbortError& e) {
    EXPECT_EQ(e.code(), abort_code::kDeviceState);
    EXPECT_STREQ(e.what(),
                 "SDO download 0x6040:00 to node 1 aborted: 0x08000022 data cannot be transferred or stored to the "
                 "application because of the present device state");
  }
  EXPECT_EQ(b.od.get_int(0x6040, 0), 0x0006) << "a refused write is not stored";
}

}  // namespace
}  // namespace bws::canopen
