// Bus specifications as written on the command line.
#include "hardware/can/bus_spec.hpp"

#include "core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace bws::can {
namespace {

using ::testing::HasSubstr;

TEST(BusSpec, ParsesUdpWithDefaultsAndSocketCan) {
  BusSpec s = parse_bus_spec("udp:47100");
  EXPECT_EQ(s.kind, BusSpec::Kind::Udp);
  EXPECT_EQ(s.base_port, 47100);
  EXPECT_EQ(s.slot, 0);
  EXPECT_EQ(s.slots, 4);
  s = parse_bus_spec("udp:47100:2");
  EXPECT_EQ(s.slot, 2);
  s = parse_bus_spec("udp:47100:5:8");
  EXPECT_EQ(s.slot, 5);
  EXPECT_EQ(s.slots, 8);
  EXPECT_EQ(to_string(s), "udp:47100:5:8");
  s = parse_bus_spec("socketcan:can0");
  EXPECT_EQ(s.kind, BusSpec::Kind::SocketCan);
  EXPECT_EQ(s.interface, "can0");
  EXPECT_EQ(to_string(s), "socketcan:can0");
}

TEST(BusSpec, AServedUdpBusNamingNoSlotTakesTheServedSlot) {
  EXPECT_EQ(parse_served_bus_spec("udp:47100").slot, 1);
  EXPECT_EQ(parse_served_bus_spec("udp:47100", 3).slot, 3);
  EXPECT_EQ(parse_served_bus_spec("udp:47100:0").slot, 0);  // named: kept
  EXPECT_EQ(parse_served_bus_spec("udp:47100:2:8").slot, 2);
  EXPECT_EQ(parse_served_bus_spec("socketcan:can0").interface, "can0");
}

TEST(BusSpec, BadSpecsAreRefusedWithTheReason) {
  const auto msg = [](const std::string& text) {
    try {
      parse_bus_spec(text);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(msg("can0"), HasSubstr("bus spec 'can0': unknown bus kind"));
  EXPECT_THAT(msg("udp:"), HasSubstr("BASEPORT is empty"));
  EXPECT_THAT(msg("udp:abc"), HasSubstr("BASEPORT 'abc' is not an integer"));
  EXPECT_THAT(msg("udp:70000"), HasSubstr("BASEPORT 70000 is outside 1..65532"));
  EXPECT_THAT(msg("udp:47100:4"), HasSubstr("SLOT 4 is outside 0..3"));
  EXPECT_THAT(msg("udp:47100:0:1"), HasSubstr("SLOTS 1 is outside 2..64"));
  EXPECT_THAT(msg("udp:1:2:3:4"), HasSubstr("too many fields"));
  EXPECT_THAT(msg("socketcan:"), HasSubstr("interface name is empty"));
}

TEST(BusSpec, OpenBusGivesTheMatchingBackEnd) {
  // Any free port block will do; the name must follow the spec.
  std::unique_ptr<Bus> bus;
  int base = 47300;
  for (; base < 64000 && !bus; base += 4) {
    try {
      bus = open_bus(parse_bus_spec("udp:" + std::to_string(base) + ":1:2"));
    } catch (const Error&) {
    }
  }
  ASSERT_TRUE(bus);
  EXPECT_EQ(bus->name(), "udp:" + std::to_string(base - 4) + ":1/2");
  EXPECT_THAT([] { open_bus(parse_bus_spec("socketcan:bwsnocan3")); },
              ::testing::ThrowsMessage<Error>(HasSubstr("'bwsnocan3'")));
}

}  // namespace
}  // namespace bws::can
