// `bws can` end to end over the UDP bridge: a simulated node (SDO server on
// its own thread and UDP slot) answers the command's SDO requests.
#include "core/error.hpp"
#include "hardware/can/udp_bus.hpp"
#include "hardware/canopen/object_dictionary.hpp"
#include "hardware/canopen/sdo_server.hpp"

#include "app/cli.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace bws::app {
int cmd_can(const std::vector<std::string>& args);
}

namespace bws {
namespace {

using ::testing::HasSubstr;

// Slot 1 of a free port block, kept open; slot 0 is left for the command.
struct NodeSide {
  std::unique_ptr<can::UdpBus> bus;
  uint16_t base = 0;
  NodeSide() {
    for (int b = 52000 + (getpid() % 200) * 8; b < 64000 && !bus; b += 8) {
      try {
        can::UdpBus probe(static_cast<uint16_t>(b), 0, 2);
        bus = std::make_unique<can::UdpBus>(static_cast<uint16_t>(b), 1, 2);
        base = static_cast<uint16_t>(b);
      } catch (const Error&) {
      }
    }
  }
  std::string spec() const { return "udp:" + std::to_string(base) + ":0:2"; }
};

// Runs `body` while a thread serves SDO from `od` as node 1.
template <class F>
void with_node(NodeSide& side, canopen::ObjectDictionary& od, F body) {
  canopen::SdoServer server(*side.bus, od, 1);
  std::atomic<bool> stop{false};
  std::thread t([&] {
    while (!stop.load()) {
      server.poll();
      std::this_thread::yield();
    }
  });
  body();
  stop = true;
  t.join();
}

canopen::ObjectDictionary drive_od() {
  canopen::ObjectDictionary od;
  od.add(0x6041, 0, canopen::OdType::U16, 0x0237, canopen::OdAccess::ReadOnly);
  od.add(0x6040, 0, canopen::OdType::U16, 0);
  od.add(0x607A, 0, canopen::OdType::I32, -2000);
  od.add_bytes(0x1008, 0, "BWS lift drive, simulated, rev 2026-12-A", canopen::OdAccess::ReadOnly);
  return od;
}

int run(const std::vector<std::string>& args, std::string& out, std::string& err) {
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  int rc = -1;
  try {
    rc = app::cmd_can(args);
  } catch (...) {
    out = ::testing::internal::GetCapturedStdout();
    err = ::testing::internal::GetCapturedStderr();
    throw;
  }
  out = ::testing::internal::GetCapturedStdout();
  err = ::testing::internal::GetCapturedStderr();
  return rc;
}

TEST(CmdCan, SdoReadWriteAndAbortOverUdp) {
  NodeSide side;
  ASSERT_TRUE(side.bus) << "no free UDP port block";
  canopen::ObjectDictionary od = drive_od();
  with_node(side, od, [&] {
    std::string out, err;
    EXPECT_EQ(run({"sdo", "read", "1", "0x6041", "0", "--bus", side.spec(), "--timeout", "10"}, out, err), 0) << err;
    EXPECT_EQ(out, "node 1 0x6041:00 = 567 (0x0237, 2 bytes)\n");
    EXPECT_EQ(run({"sdo", "read", "1", "607A", "0", "--bus", side.spec(), "--timeout", "10"}, out, err), 0) << err;
    EXPECT_EQ(out, "node 1 0x607A:00 = 4294965296 (0xFFFFF830, 4 bytes, signed -2000)\n");
    EXPECT_EQ(run({"sdo", "read", "1", "0x1008", "0", "--bus", side.spec(), "--timeout", "10"}, out, err), 0) << err;
    EXPECT_THAT(out, HasSubstr("= \"BWS lift drive, simulated, rev 2026-12-A\" (40 bytes: 42 57 53"));
    EXPECT_EQ(run({"sdo", "write", "1", "0x6040", "0", "15", "--size", "2", "--bus", side.spec(), "--timeout", "10"},
                  out, err),
              0)
        << err;
    EXPECT_EQ(out, "node 1 0x6040:00 <- 15 (2 bytes): ok\n");
    EXPECT_EQ(run({"sdo", "read", "1", "0x6042", "0", "--bus", side.spec(), "--timeout", "10"}, out, err), 1);
    EXPECT_EQ(err,
              "bws can: SDO upload 0x6042:00 from node 1 aborted: 0x06020000 object does not exist in the object "
              "dictionary\n");
    EXPECT_EQ(run({"sdo", "write", "1", "0x6040", "0", "15", "--bus", side.spec(), "--timeout", "10"}, out, err), 1);
    EXPECT_THAT(err, HasSubstr("0x06070010 data type does not match"));
  });
  EXPECT_EQ(od.get_int(0x6040, 0), 15);
}

TEST(CmdCan, SdoTimeoutWhenNoNodeAnswers) {
  NodeSide side;  // slot 1 bound but nobody serves node 9
  ASSERT_TRUE(side.bus);
  std::string out, err;
  EXPECT_EQ(run({"sdo", "read", "9", "0x1000", "0", "--bus", side.spec(), "--timeout", "0.05"}, out, err), 1);
  EXPECT_EQ(err,
            "bws can: SDO upload 0x1000:00 from node 9 aborted by client: 0x05040000 SDO protocol timed out (no "
            "response in 50 ms)\n");
}

TEST(CmdCan, DumpPrintsOneDecodedLinePerFrame) {
  NodeSide side;
  ASSERT_TRUE(side.bus);
  std::atomic<bool> stop{false};
  // Keeps sending until the dump has what it needs: the dump binds its port
  // some time after the thread starts, and earlier frames are not queued.
  std::thread sender([&] {
    can::Frame hb;
    hb.id = 0x701;
    hb.len = 1;
    hb.data[0] = 0x05;
    while (!stop.load()) {
      side.bus->send(hb);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  std::string out, err;
  const int rc = run({"dump", "--bus", side.spec(), "--count", "3", "--duration", "20"}, out, err);
  stop = true;
  sender.join();
  EXPECT_EQ(rc, 0) << err;
  std::vector<std::string> lines;
  for (size_t p = 0, q; (q = out.find('\n', p)) != std::string::npos; p = q + 1) lines.push_back(out.substr(p, q - p));
  ASSERT_EQ(lines.size(), 3u) << out;
  for (const auto& l : lines) {
    EXPECT_THAT(l, HasSubstr("  701  [1]  05 "));
    EXPECT_THAT(l, HasSubstr("heartbeat node 1: operational"));
  }
}

TEST(CmdCan, UsageErrorsNameTheBadArgument) {
  const auto usage = [](const std::vector<std::string>& args) {
    try {
      std::string out, err;
      run(args, out, err);
    } catch (const app::UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no usage error");
  };
  EXPECT_EQ(usage({"sdo", "read", "200", "0x6041", "0", "--bus", "udp:47000"}),
            "can sdo read: NODE must be a node id 1..127, got '200'");
  EXPECT_EQ(usage({"sdo", "read", "0", "0x6041", "0", "--bus", "udp:47000"}),
            "can sdo read: NODE must be a node id 1..127, got '0'");
  EXPECT_EQ(usage({"sdo", "read", "1", "0x6041z", "0", "--bus", "udp:47000"}),
            "can sdo read: INDEX must be a hex object index 0x0000..0xFFFF, got '0x6041z'");
  EXPECT_EQ(usage({"sdo", "read", "1", "0x16041", "0", "--bus", "udp:47000"}),
            "can sdo read: INDEX must be a hex object index 0x0000..0xFFFF, got '0x16041'");
  EXPECT_EQ(usage({"sdo", "read", "1", "0x6041", "256", "--bus", "udp:47000"}),
            "can sdo read: SUB must be a sub-index 0..255, got '256'");
  EXPECT_EQ(usage({"sdo", "read", "1", "0x6041", "0"}), "can sdo read: --bus SPEC is required");
  EXPECT_THAT(usage({"sdo", "read", "1", "0x6041", "0", "--bus", "tcp:1"}),
              HasSubstr("can sdo read: bus spec 'tcp:1': unknown bus kind"));
  EXPECT_EQ(usage({"sdo", "write", "1", "0x6040", "0", "300", "--size", "1", "--bus", "udp:47000"}),
            "can sdo write: VALUE 300 does not fit 1 byte(s)");
  EXPECT_EQ(usage({"sdo", "write", "1", "0x6040", "0", "3", "--size", "3", "--bus", "udp:47000"}),
            "can sdo write: --size must be 1, 2 or 4, got 3");
  EXPECT_EQ(usage({"sdo", "erase"}), "can sdo: expected 'read' or 'write', got 'erase'");
  EXPECT_EQ(usage({"frobnicate"}), "can: unknown subcommand 'frobnicate' (dump, sdo)");
  EXPECT_EQ(usage({"dump", "--bus", "udp:47000", "--count", "-1"}), "can dump: --count must be >= 0, got -1");
}

}  // namespace
}  // namespace bws
