#pragma once
// Real CAN hardware through SocketCAN: a PF_CAN / SOCK_RAW / CAN_RAW socket
// bound to one interface, non-blocking, with error frames enabled so that
// bus-off and error-passive reports from the controller arrive as frames.
// Interface state (the controller's own view, e.g. after a restart) comes
// from libsocketcan's can_get_state() over netlink: refresh_state() does that
// round trip and is for a supervisor thread; state() returns the cached value
// updated by received error frames, and is safe on the control thread.
//
// Kernels without CAN support fail socket(PF_CAN, ...) with EAFNOSUPPORT; the
// constructor then throws bws::Error saying so.

#include "core/clock.hpp"
#include "hardware/can/bus.hpp"
#include "hardware/can/frame_check.hpp"

#include <atomic>
#include <cstdint>
#include <string>

namespace bws::can {

struct SocketCanCounters {
  uint64_t sent = 0;
  uint64_t send_failed = 0;  // EAGAIN (tx queue full), ENETDOWN, invalid frame
  uint64_t received = 0;
  uint64_t error_frames = 0;
};

class SocketCanBus final : public Bus {
 public:
  // Throws bws::Error naming the interface when it does not exist, is not a CAN
  // interface, or the kernel has no SocketCAN.
  explicit SocketCanBus(const std::string& interface, const Clock* clock = nullptr);
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  std::string name() const override { return "socketcan:" + interface_; }
  bool send(const Frame& frame) override;
  // Error frames are returned too (Frame::kError, id = CAN_ERR_* classes), and
  // update state().
  bool receive(Frame& frame) override;
  BusState state() const override { return state_.load(std::memory_order_relaxed); }

  // Asks the kernel (libsocketcan can_get_state) for the controller state.
  // Blocking netlink round trip: not for the control thread.
  BusState refresh_state();

  const SocketCanCounters& counters() const { return counters_; }
  const FrameRejects& rejects() const { return rejects_; }

 private:
  std::string interface_;
  int fd_ = -1;
  const Clock* clock_;
  std::atomic<BusState> state_{BusState::Active};
  SocketCanCounters counters_;
  FrameRejects rejects_;
};

// Whether this kernel can create a PF_CAN socket; if not, `reason` says why
// (e.g. "socket(PF_CAN, SOCK_RAW, CAN_RAW): Address family not supported by
// protocol (EAFNOSUPPORT)"). Lets tests and `bws can` skip cleanly.
bool socketcan_available(std::string& reason);

}  // namespace bws::can
