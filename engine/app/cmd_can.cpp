// bws can: look at and talk to a CAN bus (SocketCAN or the UDP bridge).
//   bws can dump --bus SPEC [--count N] [--duration S]
//   bws can sdo read  NODE INDEX SUB       --bus SPEC
//   bws can sdo write NODE INDEX SUB VALUE --bus SPEC [--size 1|2|4]
// SPEC is parsed by can::parse_bus_spec (udp:BASEPORT[:SLOT[:SLOTS]] or
// socketcan:IFACE). Exit codes: 0 ok, 1 SDO abort / timeout / bus failure,
// 2 usage error.
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/clock.hpp"
#include "core/error.hpp"
#include "hardware/can/bus_spec.hpp"
#include "hardware/can/udp_bus.hpp"
#include "hardware/canopen/frame_decoder.hpp"
#include "hardware/canopen/object_dictionary.hpp"
#include "hardware/canopen/sdo_client.hpp"

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace bws::app {
namespace {

const OptionSpec kBusOption{"bus", "SPEC", "udp:BASEPORT[:SLOT[:SLOTS]] or socketcan:IFACE (required)", ""};

std::unique_ptr<can::Bus> open_bus_from(const Args& args, const Clock& clock) {
  if (!args.has("bus")) throw UsageError(args.command() + ": --bus SPEC is required");
  can::BusSpec spec;
  try {
    spec = can::parse_bus_spec(args.str("bus"));
  } catch (const Error& e) {
    throw UsageError(args.command() + ": " + e.what());
  }
  return can::open_bus(spec, &clock);
}

// Parses with strtoll in `base`; false if the text is not entirely a number.
bool parse_integer(const std::string& text, int base, long long& out) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtoll(text.c_str(), &end, base);
  return errno == 0 && *end == '\0';
}

struct SdoTarget {
  uint8_t node;
  uint16_t index;
  uint8_t sub;
};

SdoTarget parse_target(const Args& args) {
  long long node = 0, index = 0, sub = 0;
  if (!parse_integer(args.positional(0), 0, node) || node < 1 || node > 127)
    throw UsageError(args.command() + ": NODE must be a node id 1..127, got '" + args.positional(0) + "'");
  // INDEX is always hexadecimal, with or without 0x, as object indices are written.
  if (!parse_integer(args.positional(1), 16, index) || index < 0 || index > 0xFFFF)
    throw UsageError(args.command() + ": INDEX must be a hex object index 0x0000..0xFFFF, got '" +
                     args.positional(1) + "'");
  if (!parse_integer(args.positional(2), 0, sub) || sub < 0 || sub > 255)
    throw UsageError(args.command() + ": SUB must be a sub-index 0..255, got '" + args.positional(2) + "'");
  return {static_cast<uint8_t>(node), static_cast<uint16_t>(index), static_cast<uint8_t>(sub)};
}

canopen::SdoClientOptions sdo_options(const Args& args) {
  canopen::SdoClientOptions o;
  o.timeout_us = static_cast<int64_t>(args.number_in("timeout", 0.001, 60.0) * 1e6);
  o.poll_interval_us = 500;
  return o;
}

void print_value(const SdoTarget& t, const std::vector<uint8_t>& v) {
  const std::string where = "node " + std::to_string(t.node) + " " + canopen::od_address(t.index, t.sub);
  if (!v.empty() && v.size() <= 8 && (v.size() & (v.size() - 1)) == 0) {
    uint64_t u = 0;
    for (size_t i = 0; i < v.size(); ++i) u |= static_cast<uint64_t>(v[i]) << (8 * i);
    std::printf("%s = %" PRIu64 " (0x%0*" PRIX64 ", %zu byte%s", where.c_str(), u, static_cast<int>(2 * v.size()), u,
                v.size(), v.size() == 1 ? "" : "s");
    if (v.size() < 8 && (u >> (8 * v.size() - 1)) & 1)
      std::printf(", signed %" PRId64, static_cast<int64_t>(u | (~uint64_t{0} << (8 * v.size()))));
    std::printf(")\n");
    return;
  }
  bool printable = !v.empty();
  for (uint8_t c : v) printable = printable && c >= 0x20 && c < 0x7F;
  std::printf("%s = ", where.c_str());
  if (printable) std::printf("\"%s\" ", std::string(v.begin(), v.end()).c_str());
  std::printf("(%zu bytes:", v.size());
  for (uint8_t c : v) std::printf(" %02X", c);
  std::printf(")\n");
}

int sdo_read(const std::vector<std::string>& argv) {
  const Args args("can sdo read", "Reads one object of a node by SDO upload (expedited or segmented).",
                  {kBusOption, {"timeout", "S", "response timeout", "1"}}, {"NODE", "INDEX", "SUB"}, argv);
  if (args.print_help_if_requested()) return 0;
  const SdoTarget t = parse_target(args);
  SteadyClock clock;
  const auto bus = open_bus_from(args, clock);
  canopen::SdoClient client(*bus, clock, t.node, sdo_options(args));
  try {
    print_value(t, client.upload(t.index, t.sub));
  } catch (const canopen::SdoAbortError& e) {
    std::fprintf(stderr, "bws can: %s\n", e.what());
    return 1;
  }
  return 0;
}

int sdo_write(const std::vector<std::string>& argv) {
  const Args args("can sdo write", "Writes an integer to one object of a node by SDO download.",
                  {kBusOption, {"size", "1|2|4", "bytes to write", "4"}, {"timeout", "S", "response timeout", "1"}},
                  {"NODE", "INDEX", "SUB", "VALUE"}, argv);
  if (args.print_help_if_requested()) return 0;
  const SdoTarget t = parse_target(args);
  long long value = 0;
  if (!parse_integer(args.positional(3), 0, value))
    throw UsageError("can sdo write: VALUE must be an integer, got '" + args.positional(3) + "'");
  const long size = args.integer("size");
  if (size != 1 && size != 2 && size != 4)
    throw UsageError("can sdo write: --size must be 1, 2 or 4, got " + args.str("size"));
  const long long lo = -(1LL << (8 * size - 1)), hi = (1LL << (8 * size)) - 1;
  if (value < lo || value > hi)
    throw UsageError("can sdo write: VALUE " + args.positional(3) + " does not fit " + std::to_string(size) +
                     " byte(s)");
  SteadyClock clock;
  const auto bus = open_bus_from(args, clock);
  canopen::SdoClient client(*bus, clock, t.node, sdo_options(args));
  try {
    client.download_integer(t.index, t.sub, value, static_cast<size_t>(size));
  } catch (const canopen::SdoAbortError& e) {
    std::fprintf(stderr, "bws can: %s\n", e.what());
    return 1;
  }
  std::printf("node %u %s <- %lld (%ld byte%s): ok\n", t.node, canopen::od_address(t.index, t.sub).c_str(), value,
              size, size == 1 ? "" : "s");
  return 0;
}

int dump(const std::vector<std::string>& argv) {
  const Args args("can dump",
                  "Prints one line per received frame: time [s] since start, id, [len], bytes, decoded\n"
                  "CANopen meaning. Runs until --count frames or --duration seconds (0 = no limit).",
                  {kBusOption, {"count", "N", "stop after N frames", "0"}, {"duration", "S", "stop after S seconds", "0"}},
                  {}, argv);
  if (args.print_help_if_requested()) return 0;
  const long count = args.integer("count");
  if (count < 0) throw UsageError("can dump: --count must be >= 0, got " + args.str("count"));
  const double duration_s = args.number_in("duration", 0.0, 1e7);
  SteadyClock clock;
  const auto bus = open_bus_from(args, clock);
  const int64_t start_ns = clock.now_ns();
  const int64_t end_ns = duration_s > 0 ? start_ns + static_cast<int64_t>(duration_s * 1e9) : INT64_MAX;
  long frames = 0;
  can::Frame f;
  while (count == 0 || frames < count) {
    if (!bus->receive(f)) {
      const int64_t now = clock.now_ns();
      if (now >= end_ns) break;
      clock.sleep_until(now + 500'000);  // an idle bus is polled every 0.5 ms
      continue;
    }
    f.t_us -= start_ns / 1000;
    std::printf("%s\n", canopen::trace_line(f).c_str());
    std::fflush(stdout);
    ++frames;
    if (clock.now_ns() >= end_ns) break;
  }
  if (const auto* udp = dynamic_cast<const can::UdpBus*>(bus.get()); udp && udp->rejects().total() > 0)
    std::fprintf(stderr, "bws can dump: dropped %" PRIu64 " malformed datagram(s); last: %s\n",
                 udp->rejects().total(), udp->last_error().c_str());
  return 0;
}

}  // namespace

int cmd_can(const std::vector<std::string>& argv) {
  static const char* kUsage =
      "usage: bws can dump --bus SPEC [--count N] [--duration S]\n"
      "       bws can sdo read NODE INDEX SUB --bus SPEC\n"
      "       bws can sdo write NODE INDEX SUB VALUE --bus SPEC [--size 1|2|4]\n"
      "SPEC: udp:BASEPORT[:SLOT[:SLOTS]] | socketcan:IFACE   (each has --help)\n";
  if (argv.empty() || argv[0] == "--help" || argv[0] == "-h") {
    std::fputs(kUsage, argv.empty() ? stderr : stdout);
    return argv.empty() ? 2 : 0;
  }
  if (argv[0] == "dump") return dump(std::vector<std::string>(argv.begin() + 1, argv.end()));
  if (argv[0] == "sdo") {
    if (argv.size() < 2 || (argv[1] != "read" && argv[1] != "write"))
      throw UsageError("can sdo: expected 'read' or 'write'" +
                       (argv.size() < 2 ? std::string() : ", got '" + argv[1] + "'"));
    const std::vector<std::string> rest(argv.begin() + 2, argv.end());
    return argv[1] == "read" ? sdo_read(rest) : sdo_write(rest);
  }
  throw UsageError("can: unknown subcommand '" + argv[0] + "' (dump, sdo)");
}

}  // namespace bws::app
