// UDP bridge: real sockets on loopback, two and three parties in one process.
#include "hardware/can/udp_bus.hpp"

#include "core/error.hpp"

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/can.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <memory>
#include <vector>

namespace bws::can {
namespace {

using ::testing::HasSubstr;

// Finds a free block of ports so parallel test runs (and other engineers'
// processes) do not collide; the behaviour under test does not depend on it.
std::vector<std::unique_ptr<UdpBus>> open_parties(int slots, const Clock* clock = nullptr) {
  for (int base = 46000 + (getpid() % 200) * 16; base < 64000; base += 16) {
    try {
      std::vector<std::unique_ptr<UdpBus>> v;
      for (int k = 0; k < slots; ++k) v.push_back(std::make_unique<UdpBus>(base, k, slots, clock));
      return v;
    } catch (const Error&) {
    }
  }
  ADD_FAILURE() << "no free UDP port block on loopback";
  return {};
}

// Loopback delivery is immediate once sendto() returns, but receive() is
// non-blocking: poll a bounded number of times instead of sleeping.
bool receive_soon(UdpBus& bus, Frame& f) {
  for (int i = 0; i < 100000; ++i)
    if (bus.receive(f)) return true;
  return false;
}

void send_raw(uint16_t port, const void* bytes, size_t n) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::sendto(fd, bytes, n, 0, reinterpret_cast<sockaddr*>(&a), sizeof a), static_cast<ssize_t>(n));
  ::close(fd);
}

TEST(UdpBus, RoundTripsEveryFrameKind) {
  SimClock clock(2'500'000'000);
  auto p = open_parties(2, &clock);
  ASSERT_EQ(p.size(), 2u);
  std::vector<Frame> sent;
  for (uint8_t len = 0; len <= 8; ++len) {  // standard data frames of every length
    Frame f;
    f.id = 0x580 + len;
    f.len = len;
    for (uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<uint8_t>(len * 16 + i);
    sent.push_back(f);
  }
  Frame ext;
  ext.id = 0x1ABCDEF0 & 0x1FFFFFFF;
  ext.flags = Frame::kExtended;
  ext.len = 8;
  ext.data[7] = 0xEE;
  sent.push_back(ext);
  Frame rtr;
  rtr.id = 0x701;
  rtr.flags = Frame::kRemote;
  rtr.len = 1;
  sent.push_back(rtr);
  Frame ext_rtr = ext;
  ext_rtr.flags = Frame::kExtended | Frame::kRemote;
  ext_rtr.len = 0;
  sent.push_back(ext_rtr);

  for (const Frame& f : sent) ASSERT_TRUE(p[0]->send(f)) << p[0]->last_error();
  for (const Frame& want : sent) {
    Frame got;
    ASSERT_TRUE(receive_soon(*p[1], got)) << "frame id 0x" << std::hex << want.id;
    EXPECT_EQ(got.id, want.id);
    EXPECT_EQ(got.flags, want.flags);
    EXPECT_EQ(got.len, want.len);
    EXPECT_EQ(0, std::memcmp(got.data, want.data, want.flags & Frame::kRemote ? 0 : want.len));
    EXPECT_EQ(got.t_us, 2'500'000);
  }
  Frame none;
  EXPECT_FALSE(p[0]->receive(none)) << "a sender does not receive its own frames";
  EXPECT_EQ(p[1]->counters().received, sent.size());
  EXPECT_EQ(p[1]->rejects().total(), 0u);
}

// On the wall clock a frame is stamped when it reached the machine (the
// kernel's SO_TIMESTAMPNS), not when the engine got round to reading it: a
// frame read 30 ms after it arrived says so. (On a simulated clock, above,
// the stamp is the clock's time of reading.)
TEST(UdpBus, OnTheWallClockAFrameKeepsTheTimeItArrivedNotTheTimeItWasRead) {
  SteadyClock clock;
  auto p = open_parties(2, &clock);
  ASSERT_EQ(p.size(), 2u);
  Frame f;
  f.id = 0x181;
  f.len = 1;
  // The kernel turns receive stamping on for the whole machine from a work
  // queue, a moment after the first socket asks (net_enable_timestamp): until
  // then a packet is stamped when it is read. Probe until stamps are on.
  bool stamping = false;
  for (int i = 0; i < 200 && !stamping; ++i) {
    ASSERT_TRUE(p[0]->send(f));
    clock.sleep_until(clock.now_ns() + 5'000'000);
    const int64_t read_us = clock.now_ns() / 1000;
    Frame probe;
    ASSERT_TRUE(receive_soon(*p[1], probe));
    stamping = probe.t_us <= read_us - 4'000;
  }
  ASSERT_TRUE(stamping) << "no kernel receive stamps within 1 s";
  const int64_t before_send_us = clock.now_ns() / 1000;
  ASSERT_TRUE(p[0]->send(f));
  clock.sleep_until(clock.now_ns() + 30'000'000);
  const int64_t before_read_us = clock.now_ns() / 1000;
  Frame got;
  ASSERT_TRUE(receive_soon(*p[1], got));
  EXPECT_GE(got.t_us, before_send_us);
  EXPECT_LE(got.t_us, before_read_us - 29'000) << "stamped on read, not on arrival";
}

TEST(UdpBus, ThreePartiesAllHearEachOther) {
  auto p = open_parties(3);
  ASSERT_EQ(p.size(), 3u);
  Frame f;
  f.id = 0x080;
  ASSERT_TRUE(p[1]->send(f));
  Frame got;
  ASSERT_TRUE(receive_soon(*p[0], got));
  ASSERT_TRUE(receive_soon(*p[2], got));
  EXPECT_EQ(got.id, 0x080u);
  EXPECT_FALSE(p[1]->receive(got));
  EXPECT_THAT(p[1]->name(), HasSubstr(":1/3"));
}

TEST(UdpBus, GarbageDatagramsAreCountedAndSkippedNotDelivered) {
  auto p = open_parties(2);
  ASSERT_EQ(p.size(), 2u);
  UdpBus& rx = *p[1];
  const uint8_t short5[5] = {1, 2, 3, 4, 5};
  send_raw(rx.port(), short5, sizeof short5);
  uint8_t long17[17] = {};
  send_raw(rx.port(), long17, sizeof long17);
  send_raw(rx.port(), long17, 0);  // empty datagram
  struct can_frame cf;
  std::memset(&cf, 0, sizeof cf);
  cf.can_id = 0x181;
  cf.can_dlc = 9;
  send_raw(rx.port(), &cf, sizeof cf);
  cf.can_dlc = 2;
  cf.can_id = 0x3FFF;  // more than 11 bits without CAN_EFF_FLAG
  send_raw(rx.port(), &cf, sizeof cf);
  // A valid frame queued behind the garbage still arrives.
  cf.can_id = 0x205;
  cf.data[0] = 0x42;
  send_raw(rx.port(), &cf, sizeof cf);

  Frame got;
  ASSERT_TRUE(receive_soon(rx, got));
  EXPECT_EQ(got.id, 0x205u);
  EXPECT_EQ(got.len, 2);
  EXPECT_EQ(got.data[0], 0x42);
  EXPECT_FALSE(rx.receive(got));
  EXPECT_EQ(rx.rejects().count_of(FrameFault::WrongDatagramSize), 3u);
  EXPECT_EQ(rx.rejects().count_of(FrameFault::LengthOver8), 1u);
  EXPECT_EQ(rx.rejects().count_of(FrameFault::StandardIdOver11Bits), 1u);
  EXPECT_EQ(rx.counters().received, 1u);
  EXPECT_THAT(rx.last_error(), HasSubstr("standard identifier above 0x7FF"));
}

TEST(UdpBus, LastErrorNamesTheDatagramSize) {
  auto p = open_parties(2);
  ASSERT_EQ(p.size(), 2u);
  const uint8_t three[3] = {0, 0, 0};
  send_raw(p[0]->port(), three, sizeof three);
  Frame got;
  for (int i = 0; i < 1000 && p[0]->rejects().total() == 0; ++i) p[0]->receive(got);
  EXPECT_EQ(p[0]->last_error(), "datagram is not a 16-byte SocketCAN frame (3 bytes)");
}

TEST(UdpBus, InvalidFramesAreNotSent) {
  auto p = open_parties(2);
  ASSERT_EQ(p.size(), 2u);
  Frame f;
  f.id = 0x100;
  f.len = 9;
  EXPECT_FALSE(p[0]->send(f));
  EXPECT_EQ(p[0]->counters().send_failed, 1u);
  EXPECT_THAT(p[0]->last_error(), HasSubstr("dlc 9"));
  Frame got;
  EXPECT_FALSE(receive_soon(*p[1], got));
}

TEST(UdpBus, BadConfigurationAndPortInUseNameTheProblem) {
  EXPECT_THAT([] { UdpBus b(47000, 4, 4); }, ::testing::ThrowsMessage<Error>(HasSubstr("slot 4 is outside 0..3")));
  EXPECT_THAT([] { UdpBus b(47000, 0, 1); }, ::testing::ThrowsMessage<Error>(HasSubstr("slots must be 2..64")));
  EXPECT_THAT([] { UdpBus b(65535, 0, 2); }, ::testing::ThrowsMessage<Error>(HasSubstr("not all valid UDP ports")));
  auto p = open_parties(2);
  ASSERT_EQ(p.size(), 2u);
  const uint16_t taken = p[0]->port();
  try {
    UdpBus again(taken, 0, 2);
    FAIL() << "binding a port in use must throw";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot bind 127.0.0.1:" + std::to_string(taken)));
  }
}

}  // namespace
}  // namespace bws::can
