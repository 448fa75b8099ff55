#include "hardware/can/udp_bus.hpp"

#include "core/error.hpp"
#include "hardware/can/rx_timestamp.hpp"
#include "hardware/can/socketcan_frame.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace bws::can {
namespace {

sockaddr_in loopback(uint16_t port) {
  sockaddr_in a;
  std::memset(&a, 0, sizeof a);
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

// Bounded so that a flood of garbage cannot keep one receive() call busy.
constexpr int kMaxDatagramsPerReceive = 64;

}  // namespace

UdpBus::UdpBus(uint16_t base_port, int slot, int slots, const Clock* clock)
    : base_port_(base_port), slot_(slot), slots_(slots), clock_(clock) {
  if (slots < 2 || slots > 64)
    throw Error("udp bus: slots must be 2..64, got " + std::to_string(slots));
  if (slot < 0 || slot >= slots)
    throw Error("udp bus: slot " + std::to_string(slot) + " is outside 0.." + std::to_string(slots - 1));
  if (base_port == 0 || static_cast<int>(base_port) + slots - 1 > 65535)
    throw Error("udp bus: ports " + std::to_string(base_port) + ".." + std::to_string(base_port + slots - 1) +
                " are not all valid UDP ports");
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw Error(std::string("udp bus: socket() failed: ") + std::strerror(errno));
  const sockaddr_in self = loopback(port());
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&self), sizeof self) != 0) {
    const int e = errno;
    ::close(fd_);
    throw Error("udp bus: cannot bind 127.0.0.1:" + std::to_string(port()) + " (slot " + std::to_string(slot) +
                "): " + std::strerror(e));
  }
  enable_rx_timestamps(fd_);  // refused: stamped on read
}

UdpBus::~UdpBus() {
  if (fd_ >= 0) ::close(fd_);
}

std::string UdpBus::name() const {
  return "udp:" + std::to_string(base_port_) + ":" + std::to_string(slot_) + "/" + std::to_string(slots_);
}

bool UdpBus::send(const Frame& frame) {
  const FrameFault fault = check_outgoing(frame);
  if (fault != FrameFault::None) {
    rejects_.count(fault, fault == FrameFault::LengthOver8 ? frame.len : frame.id);
    ++counters_.send_failed;
    return false;
  }
  uint8_t wire[kSocketCanFrameSize];
  encode_socketcan(frame, wire);
  bool all = true;
  for (int k = 0; k < slots_; ++k) {
    if (k == slot_) continue;
    const sockaddr_in peer = loopback(static_cast<uint16_t>(base_port_ + k));
    const ssize_t n = ::sendto(fd_, wire, sizeof wire, 0, reinterpret_cast<const sockaddr*>(&peer), sizeof peer);
    // A slot nobody has bound is not an error on an unconnected UDP socket;
    // a full socket buffer is (the frame did not reach every party).
    if (n != static_cast<ssize_t>(sizeof wire)) {
      last_errno_ = errno;
      all = false;
    }
  }
  if (all) {
    ++counters_.sent;
  } else {
    ++counters_.send_failed;
  }
  return all;
}

bool UdpBus::receive(Frame& frame) {
  // One byte more than a frame, with MSG_TRUNC reporting the real size, so an
  // oversized datagram is recognised rather than silently cut to 16 bytes.
  uint8_t buf[kSocketCanFrameSize + 1];
  for (int i = 0; i < kMaxDatagramsPerReceive; ++i) {
    int64_t age_ns = 0;
    const ssize_t n = receive_stamped(fd_, buf, sizeof buf, MSG_DONTWAIT | MSG_TRUNC, age_ns);
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) last_errno_ = errno;
      return false;
    }
    if (n != static_cast<ssize_t>(kSocketCanFrameSize)) {
      rejects_.count(FrameFault::WrongDatagramSize, static_cast<uint64_t>(n));
      continue;
    }
    const FrameFault fault = decode_socketcan(buf, frame);
    if (fault != FrameFault::None) {
      rejects_.count(fault, fault == FrameFault::LengthOver8 ? buf[4] : frame.id);
      continue;
    }
    // The kernel's arrival time on a real-time clock (rx_timestamp.hpp); a
    // simulated clock's time is the time of reading.
    frame.t_us = clock_ ? (clock_->now_ns() - (clock_->real_time() ? age_ns : 0)) / 1000 : 0;
    ++counters_.received;
    return true;
  }
  return false;
}

std::string UdpBus::last_error() const {
  std::string s = rejects_.last_error();
  if (last_errno_ != 0) s += (s.empty() ? "" : "; ") + std::string("socket: ") + std::strerror(last_errno_);
  return s;
}

}  // namespace bws::can
