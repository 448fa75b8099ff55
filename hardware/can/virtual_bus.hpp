#pragma once
// In-process CAN bus for tests and batch simulation (DESIGN.md §5, after
// lely-core's virtual bus). A Hub is the wire; each VirtualBus is one node's
// controller on it. A frame sent by one endpoint is received, in FIFO order,
// by every other endpoint (not by the sender, as on a real controller without
// loopback). Each endpoint's receive queue is a fixed ring (no allocation on
// send/receive); a full queue drops the new frame and counts an overflow.
//
// Thread-safe: endpoints may be used from different threads (a simulated node
// on its own thread). A short mutex-protected copy per call; never waits for
// a peer.
//
// Fault injection: bus-off of one endpoint (its send fails, it receives
// nothing) or of the whole hub, and seeded random drop / single-bit data
// corruption per delivery (bws::Rng, so a seed reproduces the same faults).

#include "core/clock.hpp"
#include "hardware/can/bus.hpp"
#include "hardware/can/frame_check.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace bws::can {

namespace detail {
struct HubCore;
struct EndpointCore;
}  // namespace detail

struct VirtualBusCounters {
  uint64_t sent = 0;            // frames accepted by send()
  uint64_t send_refused = 0;    // send() returned false (bus off or invalid frame)
  uint64_t received = 0;        // frames returned by receive()
  uint64_t overflows = 0;       // frames lost because this endpoint's queue was full
  uint64_t dropped = 0;         // frames lost by injected random drop
  uint64_t corrupted = 0;       // frames delivered with an injected bit flip
};

class VirtualBus final : public Bus {
 public:
  class Hub {
   public:
    // clock: stamps Frame::t_us on delivery (nullptr: t_us stays 0).
    // queue_capacity: frames each endpoint can hold before it overflows.
    explicit Hub(const Clock* clock = nullptr, size_t queue_capacity = 1024);
    ~Hub();
    Hub(const Hub&) = delete;
    Hub& operator=(const Hub&) = delete;

    // A new endpoint on this wire. Endpoints may outlive the hub (they then
    // see an empty, silent bus).
    std::unique_ptr<VirtualBus> connect(const std::string& name);
    size_t endpoints() const;

    // A gateway's hub: a frame sent with a receive stamp (bridged in from a
    // socket back-end, t_us != 0) is delivered with that stamp, the time it
    // reached the machine, not the time it was forwarded. Frames sent with
    // t_us == 0 are stamped as above. Off by default.
    void keep_sender_stamps(bool keep);
    // Whole-wire bus-off: every send fails, nothing is delivered.
    void set_bus_off(bool off);
    // Per-delivery random faults, drawn from Rng(seed). Probabilities in [0,1].
    void set_random_faults(double drop_probability, double corrupt_probability, uint64_t seed);

   private:
    std::shared_ptr<detail::HubCore> core_;
  };

  ~VirtualBus() override;
  std::string name() const override;
  bool send(const Frame& frame) override;
  bool receive(Frame& frame) override;
  BusState state() const override;

  // This controller alone goes bus-off (as after too many transmit errors).
  void set_bus_off(bool off);
  VirtualBusCounters counters() const;
  // Frames refused by validation, with reasons.
  FrameRejects rejects() const;
  size_t queued() const;

 private:
  VirtualBus(std::shared_ptr<detail::HubCore> hub, std::shared_ptr<detail::EndpointCore> self);
  std::shared_ptr<detail::HubCore> hub_;
  std::shared_ptr<detail::EndpointCore> self_;
};

}  // namespace bws::can
