#pragma once
// Bridge between an outside bus (the UDP link to the other process) and one
// endpoint on a process's in-process hub (its model of the CAN wire).
// CAN frames cross both ways; the simulation-only frames (sim_frames.hpp)
// that arrive from outside go to a handler instead of onto the wire, so the
// physics and its lock-step keep running while the modelled wire is bus-off.
// Never blocks.

#include "hardware/can/bus.hpp"
#include "hardware/can/virtual_bus.hpp"

#include <cstdint>
#include <functional>

namespace bws::simcan {

struct BridgeCounters {
  uint64_t to_outside = 0, to_outside_refused = 0;  // refused: the outside send failed
  uint64_t to_hub = 0, to_hub_refused = 0;          // refused: the hub endpoint is bus-off
  uint64_t sim_frames = 0;
};

class Bridge {
 public:
  using SimHandler = std::function<void(const can::Frame&)>;
  Bridge(can::Bus& outside, can::VirtualBus& hub_port) : outside_(outside), port_(hub_port) {}

  // Everything the hub has carried since the last call goes outside.
  void to_outside();
  // Everything waiting outside: CAN frames onto the hub, in order; each
  // simulation-only frame to on_sim at its place in that order. Returns
  // whether anything arrived.
  bool from_outside(const SimHandler& on_sim);
  // One CAN frame from outside onto the hub (counted; refused while the endpoint is bus-off).
  void to_hub(const can::Frame& f);
  const BridgeCounters& counters() const { return counters_; }

 private:
  can::Bus& outside_;
  can::VirtualBus& port_;
  BridgeCounters counters_;
};

// One round of waiting for a datagram: a 20 us sleep. Sleeping rather than
// spinning or yielding matters when the cores are shared: a yielding waiter
// hands its slice to whatever else runs, while a sleeper woken by its timer is
// scheduled promptly (measured: an 8 s lock-step session took 41 s with
// yields and 4.3 s with sleeps on a loaded 2-core machine).
void idle_pause();

}  // namespace bws::simcan
