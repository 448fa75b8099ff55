#pragma once
// Heartbeat consumer (CiA 301 §7.2.8.3.2.2): per watched node, the last NMT
// state it reported and whether its heartbeat is overdue. A node counts as
// lost when no heartbeat has arrived for longer than its timeout, measured
// from the last heartbeat, or from arm() if none has come yet (a node that
// never speaks is lost too). A new heartbeat clears the loss.
//
// Control-thread safe: fixed table of 128 nodes, no allocation, no
// exceptions after configuration. Time is passed in (a Clock's now or a
// frame's t_us), so tests run on simulated time.

#include "core/clock.hpp"
#include "hardware/can/bus.hpp"

#include <array>
#include <cstdint>
#include <string>

namespace bws::canopen {

struct HeartbeatStatus {
  bool watched = false;
  bool seen = false;       // at least one heartbeat since arm()
  bool lost = false;
  uint8_t state = 0;       // last NMT state byte (nmt.hpp NmtState)
  int64_t last_us = 0;     // time of the last heartbeat (or of arm())
  int64_t timeout_us = 0;
  uint64_t boot_ups = 0;   // boot-up messages seen: each is a node (re)start
  uint64_t losses = 0;     // times the node went from alive to lost
};

class HeartbeatConsumer {
 public:
  // Configuration (not on the control thread): throw bws::Error on a bad node
  // id or timeout.
  void watch(uint8_t node, int64_t timeout_us);
  // Starts timing every watched node from now_us.
  void arm(int64_t now_us);
  void arm(const Clock& clock) { arm(clock.now_ns() / 1000); }

  // Takes a heartbeat frame of a watched node; returns whether it was one.
  bool on_frame(const can::Frame& f, int64_t now_us);
  // Checks every watched node at now_us; returns how many became lost at this call.
  int update(int64_t now_us);
  int update(const Clock& clock) { return update(clock.now_ns() / 1000); }

  const HeartbeatStatus& status(uint8_t node) const { return nodes_[node & 0x7F]; }
  bool lost(uint8_t node) const { return nodes_[node & 0x7F].lost; }
  bool any_lost() const;

  // "node 3 heartbeat lost (none for 150 ms, timeout 100 ms)", or
  // "node 3 heartbeat lost (never received, timeout 100 ms)". For logs/UI:
  // formats, so not on the control thread.
  std::string describe(uint8_t node, int64_t now_us) const;

 private:
  std::array<HeartbeatStatus, 128> nodes_{};
};

}  // namespace bws::canopen
