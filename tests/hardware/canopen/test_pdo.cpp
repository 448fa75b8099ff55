// PDO packing and the SDO sequence that configures a node's mapping.
#include "hardware/canopen/pdo.hpp"
#include "hardware/canopen/pdo_config.hpp"
#include "sdo_fixture.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>

namespace bws::canopen {
namespace {

using ::testing::HasSubstr;

// CiA 402 CSP set-point: controlword (u16) + target position (i32).
PdoMapping csp_rpdo() { return PdoMapping{{{0x6040, 0, 16, false}, {0x607A, 0, 32, true}}}; }

TEST(Pdo, PackUnpackRoundTripWithSignedAndBitFields) {
  const PdoMapping m{{{0x6041, 0, 16, false}, {0x6064, 0, 32, true}, {0x2001, 1, 1, false}, {0x2001, 2, 7, true}}};
  m.validate();
  EXPECT_EQ(m.payload_bytes(), 7u);
  const int64_t in[4] = {0x1237, -1000000, 1, -3};
  can::Frame f;
  ASSERT_TRUE(pack_pdo(m, in, 4, f));
  ASSERT_EQ(f.len, 7);
  // Little-endian, first entry at bit 0: 37 12 | C0 BD F0 FF | bit 0 = 1, bits 1..7 = -3 (0x7D)
  EXPECT_EQ(f.data[0], 0x37);
  EXPECT_EQ(f.data[1], 0x12);
  EXPECT_EQ(f.data[2], 0xC0);
  EXPECT_EQ(f.data[5], 0xFF);
  EXPECT_EQ(f.data[6], static_cast<uint8_t>(1 | (0x7D << 1)));
  int64_t out[4] = {};
  ASSERT_TRUE(unpack_pdo(m, f, out, 4));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(out[i], in[i]) << "entry " << i;
}

TEST(Pdo, UnsignedValuesAreTruncatedAndShortFramesRefused) {
  const PdoMapping m{{{0x6040, 0, 16, false}}};
  const int64_t in[1] = {0x12345};
  can::Frame f;
  ASSERT_TRUE(pack_pdo(m, in, 1, f));
  int64_t out[1];
  ASSERT_TRUE(unpack_pdo(m, f, out, 1));
  EXPECT_EQ(out[0], 0x2345);
  f.len = 1;
  EXPECT_FALSE(unpack_pdo(m, f, out, 1));
  EXPECT_FALSE(pack_pdo(m, in, 2, f)) << "value count must match the mapping";
}

TEST(Pdo, Full64BitEntry) {
  const PdoMapping m{{{0x2002, 0, 64, true}}};
  const int64_t in[1] = {INT64_MIN + 5};
  can::Frame f;
  ASSERT_TRUE(pack_pdo(m, in, 1, f));
  int64_t out[1];
  ASSERT_TRUE(unpack_pdo(m, f, out, 1));
  EXPECT_EQ(out[0], in[0]);
}

TEST(Pdo, InvalidMappingsNameTheEntry) {
  const PdoMapping zero_bits{{{0x6040, 0, 16}, {0x607A, 0, 0}}};
  const PdoMapping too_long{{{0x6040, 0, 32}, {0x607A, 0, 40}}};
  EXPECT_THAT([&] { zero_bits.validate(); },
              ::testing::ThrowsMessage<Error>(HasSubstr("entry 2 (0x607A:00) has 0 bits")));
  EXPECT_THAT([&] { too_long.validate(); },
              ::testing::ThrowsMessage<Error>(HasSubstr("72 bits do not fit")));
}

TEST(PdoConfig, SequenceFollowsCia301Order) {
  const auto seq = pdo_config_sequence(PdoKind::Rpdo, 1, 0x201, csp_rpdo());
  ASSERT_EQ(seq.size(), 7u);
  const auto expect = [&](size_t i, uint16_t index, uint8_t sub, int64_t value, uint8_t size) {
    EXPECT_EQ(seq[i].index, index) << "step " << i;
    EXPECT_EQ(seq[i].sub, sub) << "step " << i;
    EXPECT_EQ(seq[i].value, value) << "step " << i;
    EXPECT_EQ(seq[i].size, size) << "step " << i;
  };
  expect(0, 0x1400, 1, 0x80000201, 4);  // disable
  expect(1, 0x1600, 0, 0, 1);           // clear
  expect(2, 0x1600, 1, 0x60400010, 4);  // controlword, 16 bits
  expect(3, 0x1600, 2, 0x607A0020, 4);  // target position, 32 bits
  expect(4, 0x1600, 0, 2, 1);           // count
  expect(5, 0x1400, 2, 1, 1);           // synchronous, every SYNC
  expect(6, 0x1400, 1, 0x201, 4);       // enable
  const auto tpdo = pdo_config_sequence(PdoKind::Tpdo, 2, 0x281, csp_rpdo());
  EXPECT_EQ(tpdo.front().index, 0x1801);
  EXPECT_EQ(tpdo[1].index, 0x1A01);
  EXPECT_THAT([] { pdo_config_sequence(PdoKind::Tpdo, 1, 0x181, csp_rpdo(), 254); },
              ::testing::ThrowsMessage<Error>(HasSubstr("transmission type 254 is not synchronous")));
}

TEST(PdoConfig, ConfiguresASimulatedNodeOverSdo) {
  testing::SdoBench b;
  add_pdo_objects(b.od, PdoKind::Rpdo, 1, 0x201);
  add_pdo_objects(b.od, PdoKind::Tpdo, 1, 0x181);
  configure_pdo(b.client, PdoKind::Rpdo, 1, 0x201, csp_rpdo());
  const PdoMapping got = pdo_mapping_from_od(b.od, PdoKind::Rpdo, 1);
  ASSERT_EQ(got.entries.size(), 2u);
  EXPECT_EQ(got.entries[0].index, 0x6040);
  EXPECT_EQ(got.entries[1].bits, 32);
  EXPECT_TRUE(got.entries[1].is_signed) << "0x607A is INTEGER32 in the dictionary";
  EXPECT_EQ(pdo_cob_id_from_od(b.od, PdoKind::Rpdo, 1), 0x201u);
  EXPECT_EQ(b.od.get_int(0x1400, 2), 1);

  // The node side packs with what the master configured: same bytes.
  const int64_t v[2] = {0x000F, -5000};
  can::Frame master_side, node_side;
  ASSERT_TRUE(pack_pdo(csp_rpdo(), v, 2, master_side));
  ASSERT_TRUE(pack_pdo(got, v, 2, node_side));
  EXPECT_EQ(0, std::memcmp(master_side.data, node_side.data, 8));
}

TEST(PdoConfig, NodeRefusesMappingChangesWhileThePdoIsValid) {
  testing::SdoBench b;
  add_pdo_objects(b.od, PdoKind::Tpdo, 1, 0x181);
  configure_pdo(b.client, PdoKind::Tpdo, 1, 0x181, PdoMapping{{{0x6041, 0, 16}}});
  EXPECT_THAT([&] { b.client.download_integer(0x1A00, 0, 0, 1); },
              ::testing::ThrowsMessage<SdoAbortError>(HasSubstr("0x1A00:00 to node 1 aborted: 0x08000022")));
  EXPECT_THAT([&] { b.client.download_integer(0x1800, 1, 0x182, 4); },
              ::testing::ThrowsMessage<SdoAbortError>(HasSubstr("0x06090030 invalid value for parameter")));
  // Disabled, but entries need map:00 = 0 first.
  b.client.download_integer(0x1800, 1, 0x80000181, 4);
  EXPECT_THAT([&] { b.client.download_integer(0x1A00, 1, 0x60640020, 4); },
              ::testing::ThrowsMessage<SdoAbortError>(HasSubstr("0x08000022")));
  b.client.download_integer(0x1A00, 0, 0, 1);
  EXPECT_THAT([&] { b.client.download_integer(0x1A00, 1, 0x99990020, 4); },
              ::testing::ThrowsMessage<SdoAbortError>(HasSubstr("0x06040041 object cannot be mapped")));
}

}  // namespace
}  // namespace bws::canopen
