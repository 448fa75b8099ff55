#pragma once
// UDP bridge: a multi-party CAN bus on the loopback interface, so a simulated
// drive can run as a separate process (DESIGN.md §5).
//
// Layout: one datagram = one frame = the 16 bytes of the kernel's
// `struct can_frame` (socketcan_frame.hpp). A bus has `slots` parties; the
// party in slot k binds 127.0.0.1:(base_port + k) and sends each frame to
// every other port base_port .. base_port + slots - 1 (unicast, so no route or
// multicast setup is needed). A sender never receives its own frames.
//
// Non-blocking sockets: send() and receive() never wait. A datagram that is
// not exactly 16 bytes, or has dlc > 8 or an out-of-range id, is dropped and
// counted (rejects(), last_error()): a peer sending garbage cannot crash or
// confuse the receiver. Malformed datagrams are skipped so that a valid frame
// queued behind them is still returned by the same receive() call.

#include "core/clock.hpp"
#include "hardware/can/bus.hpp"
#include "hardware/can/frame_check.hpp"

#include <cstdint>
#include <string>

namespace bws::can {

struct UdpBusCounters {
  uint64_t sent = 0;          // frames sent to all peers
  uint64_t send_failed = 0;   // send() returned false (socket buffer full, invalid frame)
  uint64_t received = 0;      // valid frames returned by receive()
};

class UdpBus final : public Bus {
 public:
  // Throws bws::Error naming the port if the slot is out of range or the port
  // cannot be bound (e.g. already in use). clock stamps Frame::t_us (nullptr: 0).
  UdpBus(uint16_t base_port, int slot, int slots, const Clock* clock = nullptr);
  ~UdpBus() override;
  UdpBus(const UdpBus&) = delete;
  UdpBus& operator=(const UdpBus&) = delete;

  std::string name() const override;  // "udp:BASE:SLOT/SLOTS"
  bool send(const Frame& frame) override;
  bool receive(Frame& frame) override;
  BusState state() const override { return BusState::Active; }

  uint16_t port() const { return static_cast<uint16_t>(base_port_ + slot_); }
  const UdpBusCounters& counters() const { return counters_; }
  const FrameRejects& rejects() const { return rejects_; }
  // Text of the last refused frame or datagram (or socket error); "" if none.
  std::string last_error() const;

 private:
  int fd_ = -1;
  uint16_t base_port_;
  int slot_, slots_;
  const Clock* clock_;
  UdpBusCounters counters_;
  FrameRejects rejects_;
  int last_errno_ = 0;
};

}  // namespace bws::can
