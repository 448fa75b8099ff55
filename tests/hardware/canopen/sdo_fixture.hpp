#pragma once
// A master and one simulated node on a virtual bus, on simulated time: the
// SDO client's between-polls hook steps the node's SDO server, so the
// blocking client runs single-threaded and deterministically.

#include "core/clock.hpp"
#include "hardware/can/virtual_bus.hpp"
#include "hardware/canopen/object_dictionary.hpp"
#include "hardware/canopen/sdo_client.hpp"
#include "hardware/canopen/sdo_server.hpp"

#include <memory>
#include <string>

namespace bws::canopen::testing {

// 40 bytes: 5 full segments + 5 bytes, exercising toggle and the last-segment bit.
inline const std::string kDeviceName = "BWS lift drive, simulated, rev 2026-12-A";

struct SdoBench {
  SimClock clock;
  can::VirtualBus::Hub hub{&clock};
  std::unique_ptr<can::VirtualBus> master = hub.connect("master");
  std::unique_ptr<can::VirtualBus> node_bus = hub.connect("node");
  ObjectDictionary od;
  SdoServer server{*node_bus, od, 1};
  SdoClient client{*master, clock, 1, options()};

  SdoClientOptions options() {
    SdoClientOptions o;
    o.timeout_us = 100'000;
    o.poll_interval_us = 100;
    o.between_polls = [this] { server.poll(); };
    return o;
  }

  SdoBench() {
    od.add(0x1000, 0, OdType::U32, 0x00020192, OdAccess::ReadOnly);  // device type: CiA 402
    od.add_bytes(0x1008, 0, kDeviceName, OdAccess::ReadOnly);
    od.add(0x6040, 0, OdType::U16, 0);
    od.add(0x6041, 0, OdType::U16, 0x0237, OdAccess::ReadOnly);
    od.add(0x6060, 0, OdType::I8, 8);
    od.add(0x607A, 0, OdType::I32, -123456);
    od.add(0x2000, 0, OdType::U8, 2, OdAccess::ReadOnly);
    od.add_bytes(0x2000, 1, "", OdAccess::ReadWrite, 64);
    od.add(0x2000, 2, OdType::U32, 0, OdAccess::WriteOnly);
  }
};

}  // namespace bws::canopen::testing
