#pragma once
// Bus specifications as written on a command line, one parser for every
// command that opens a bus (`bws can`, `bws simulate --drive udp`):
//   udp:BASEPORT[:SLOT[:SLOTS]]   UDP bridge (udp_bus.hpp); SLOT default 0,
//                                 SLOTS default 4
//   socketcan:IFACE               SocketCAN interface, e.g. socketcan:can0

#include "core/clock.hpp"
#include "hardware/can/bus.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace bws::can {

struct BusSpec {
  enum class Kind { Udp, SocketCan } kind = Kind::Udp;
  uint16_t base_port = 0;   // udp
  int slot = 0;             // udp
  int slots = 4;            // udp
  std::string interface;    // socketcan
};

// Throws bws::Error quoting the spec and saying what is wrong.
BusSpec parse_bus_spec(const std::string& text);
// The same, for a program that serves the bus to an engine (`bws sim-drive`,
// `bws sim-rig`): "udp:BASE" naming no slot takes served_slot, so that the
// engine's default slot 0 stays free.
BusSpec parse_served_bus_spec(const std::string& text, int served_slot = 1);
std::string to_string(const BusSpec& spec);
std::unique_ptr<Bus> open_bus(const BusSpec& spec, const Clock* clock = nullptr);

}  // namespace bws::can
