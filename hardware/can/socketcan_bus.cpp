#include "hardware/can/socketcan_bus.hpp"

#include "core/error.hpp"
#include "hardware/can/rx_timestamp.hpp"
#include "hardware/can/socketcan_frame.hpp"

#include <libsocketcan.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/netlink.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace bws::can {
namespace {

std::string errno_text(int e) {
  std::string s = std::strerror(e);
  if (e == EAFNOSUPPORT) s += " (EAFNOSUPPORT)";
  return s;
}

BusState from_kernel_state(int s) {
  switch (s) {
    case CAN_STATE_ERROR_ACTIVE:
    case CAN_STATE_ERROR_WARNING: return BusState::Active;
    case CAN_STATE_ERROR_PASSIVE: return BusState::ErrorPassive;
    case CAN_STATE_BUS_OFF: return BusState::BusOff;
    default: return BusState::Down;  // stopped, sleeping
  }
}

}  // namespace

bool socketcan_available(std::string& reason) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    reason = "socket(PF_CAN, SOCK_RAW, CAN_RAW): " + errno_text(errno);
    return false;
  }
  ::close(fd);
  reason.clear();
  return true;
}

SocketCanBus::SocketCanBus(const std::string& interface, const Clock* clock)
    : interface_(interface), clock_(clock) {
  if (interface.empty() || interface.size() >= IFNAMSIZ)
    throw Error("socketcan: invalid interface name '" + interface + "'");
  const unsigned index = ::if_nametoindex(interface.c_str());
  if (index == 0) throw Error("socketcan: no network interface '" + interface + "': " + errno_text(errno));
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0)
    throw Error("socketcan: cannot open a CAN socket for '" + interface +
                "': socket(PF_CAN, SOCK_RAW, CAN_RAW): " + errno_text(errno));
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0) {
    const int e = errno;
    ::close(fd_);
    throw Error("socketcan: cannot enable error frames on '" + interface + "': " + errno_text(e));
  }
  sockaddr_can addr;
  std::memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(fd_);
    throw Error("socketcan: cannot bind to '" + interface + "' (not a CAN interface?): " + errno_text(e));
  }
  enable_rx_timestamps(fd_);  // refused: stamped on read
  refresh_state();
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

bool SocketCanBus::send(const Frame& frame) {
  const FrameFault fault = check_outgoing(frame);
  if (fault != FrameFault::None) {
    rejects_.count(fault, fault == FrameFault::LengthOver8 ? frame.len : frame.id);
    ++counters_.send_failed;
    return false;
  }
  uint8_t wire[kSocketCanFrameSize];
  encode_socketcan(frame, wire);
  const ssize_t n = ::send(fd_, wire, sizeof wire, MSG_DONTWAIT);
  if (n != static_cast<ssize_t>(sizeof wire)) {
    ++counters_.send_failed;
    return false;
  }
  ++counters_.sent;
  return true;
}

bool SocketCanBus::receive(Frame& frame) {
  uint8_t buf[kSocketCanFrameSize];
  // Bounded like the UDP bridge: malformed frames cannot keep one call busy.
  for (int i = 0; i < 64; ++i) {
    int64_t age_ns = 0;
    const ssize_t n = receive_stamped(fd_, buf, sizeof buf, MSG_DONTWAIT, age_ns);
    if (n < 0) return false;
    if (n != static_cast<ssize_t>(kSocketCanFrameSize)) {
      rejects_.count(FrameFault::WrongDatagramSize, static_cast<uint64_t>(n));
      continue;
    }
    const FrameFault fault = decode_socketcan(buf, frame);
    if (fault != FrameFault::None) {
      rejects_.count(fault, frame.id);
      continue;
    }
    // The kernel's arrival time on a real-time clock (rx_timestamp.hpp); a
    // simulated clock's time is the time of reading.
    frame.t_us = clock_ ? (clock_->now_ns() - (clock_->real_time() ? age_ns : 0)) / 1000 : 0;
    if (frame.flags & Frame::kError) {
      ++counters_.error_frames;
      if (frame.id & CAN_ERR_BUSOFF) {
        state_.store(BusState::BusOff, std::memory_order_relaxed);
      } else if (frame.id & CAN_ERR_RESTARTED) {
        state_.store(BusState::Active, std::memory_order_relaxed);
      } else if ((frame.id & CAN_ERR_CRTL) &&
                 (frame.data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE))) {
        state_.store(BusState::ErrorPassive, std::memory_order_relaxed);
      }
    }
    ++counters_.received;
    return true;
  }
  return false;
}

BusState SocketCanBus::refresh_state() {
  int s = 0;
  // Virtual interfaces (vcan) have no controller state: treat as active.
  const BusState st = ::can_get_state(interface_.c_str(), &s) == 0 ? from_kernel_state(s) : BusState::Active;
  state_.store(st, std::memory_order_relaxed);
  return st;
}

}  // namespace bws::can
