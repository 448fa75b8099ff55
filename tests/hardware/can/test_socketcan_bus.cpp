// SocketCAN back-end. This machine's kernel has no CAN (DESIGN.md §5): the
// round-trip test skips with the reason; the error paths run everywhere.
#include "hardware/can/socketcan_bus.hpp"

#include "core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <net/if.h>

namespace bws::can {
namespace {

using ::testing::HasSubstr;

TEST(SocketCanBus, MissingInterfaceThrowsNamingIt) {
  EXPECT_THAT([] { SocketCanBus b("bwsnocan7"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no network interface 'bwsnocan7'")));
  EXPECT_THAT([] { SocketCanBus b("an-interface-name-that-is-too-long"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("invalid interface name")));
}

TEST(SocketCanBus, OpensAndSendsOnVcanWhenTheKernelHasCan) {
  std::string reason;
  if (!socketcan_available(reason)) {
    EXPECT_THAT(reason, HasSubstr("socket(PF_CAN"));
    // The back-end reports the same reason rather than failing obscurely.
    EXPECT_THAT([] { SocketCanBus b("lo"); }, ::testing::ThrowsMessage<Error>(HasSubstr("socket(PF_CAN")));
    GTEST_SKIP() << "no SocketCAN in this kernel (EAFNOSUPPORT): " << reason;
  }
  // With CAN support: "lo" exists but is not a CAN interface.
  EXPECT_THAT([] { SocketCanBus b("lo"); }, ::testing::ThrowsMessage<Error>(HasSubstr("'lo'")));
  if (!if_nametoindex("vcan0")) GTEST_SKIP() << "SocketCAN present but no vcan0 interface to test against";
  SocketCanBus tx("vcan0"), rx("vcan0");
  Frame f;
  f.id = 0x123;
  f.len = 2;
  f.data[0] = 0xAB;
  ASSERT_TRUE(tx.send(f));
  Frame got;
  bool ok = false;
  for (int i = 0; i < 100000 && !ok; ++i) ok = rx.receive(got);
  ASSERT_TRUE(ok);
  EXPECT_EQ(got.id, 0x123u);
  EXPECT_EQ(got.data[0], 0xAB);
  EXPECT_EQ(rx.state(), BusState::Active);
}

}  // namespace
}  // namespace bws::can
