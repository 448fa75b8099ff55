#include "hardware/can/bus_spec.hpp"

#include "core/error.hpp"
#include "hardware/can/socketcan_bus.hpp"
#include "hardware/can/udp_bus.hpp"

#include <cerrno>
#include <cstdlib>
#include <vector>

namespace bws::can {
namespace {

[[noreturn]] void bad(const std::string& text, const std::string& why) {
  throw Error("bus spec '" + text + "': " + why +
              " (expected udp:BASEPORT[:SLOT[:SLOTS]] or socketcan:IFACE)");
}

long to_long(const std::string& text, const std::string& field, const std::string& value, long lo, long hi) {
  if (value.empty()) bad(text, field + " is empty");
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') bad(text, field + " '" + value + "' is not an integer");
  if (v < lo || v > hi)
    bad(text, field + " " + value + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    const size_t p = s.find(sep, start);
    parts.push_back(s.substr(start, p == std::string::npos ? std::string::npos : p - start));
    if (p == std::string::npos) return parts;
    start = p + 1;
  }
}

}  // namespace

BusSpec parse_bus_spec(const std::string& text) {
  BusSpec spec;
  if (text.rfind("socketcan:", 0) == 0) {
    spec.kind = BusSpec::Kind::SocketCan;
    spec.interface = text.substr(10);
    if (spec.interface.empty()) bad(text, "interface name is empty");
    if (spec.interface.size() > 15) bad(text, "interface name is longer than 15 characters");
    return spec;
  }
  if (text.rfind("udp:", 0) == 0) {
    const std::vector<std::string> p = split(text.substr(4), ':');
    if (p.size() > 3) bad(text, "too many fields");
    spec.kind = BusSpec::Kind::Udp;
    if (p.size() > 2) spec.slots = static_cast<int>(to_long(text, "SLOTS", p[2], 2, 64));
    spec.base_port = static_cast<uint16_t>(to_long(text, "BASEPORT", p[0], 1, 65535 - (spec.slots - 1)));
    if (p.size() > 1) spec.slot = static_cast<int>(to_long(text, "SLOT", p[1], 0, spec.slots - 1));
    return spec;
  }
  bad(text, "unknown bus kind");
}

BusSpec parse_served_bus_spec(const std::string& text, int served_slot) {
  BusSpec spec = parse_bus_spec(text);
  if (spec.kind == BusSpec::Kind::Udp && text.find(':', 4) == std::string::npos) spec.slot = served_slot;
  return spec;
}

std::string to_string(const BusSpec& spec) {
  if (spec.kind == BusSpec::Kind::SocketCan) return "socketcan:" + spec.interface;
  return "udp:" + std::to_string(spec.base_port) + ":" + std::to_string(spec.slot) + ":" + std::to_string(spec.slots);
}

std::unique_ptr<Bus> open_bus(const BusSpec& spec, const Clock* clock) {
  if (spec.kind == BusSpec::Kind::SocketCan) return std::make_unique<SocketCanBus>(spec.interface, clock);
  return std::make_unique<UdpBus>(spec.base_port, spec.slot, spec.slots, clock);
}

}  // namespace bws::can
