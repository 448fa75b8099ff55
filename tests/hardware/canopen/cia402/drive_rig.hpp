#pragma once
// Test rig: a simulated CiA 402 drive node in front of a test axis, on
// bws_can's in-process VirtualBus, with a master-side endpoint and a stepped
// SimClock. step() is one 1 ms control tick; service() runs the plant and the
// node at the current simulated time (what blocking SDO calls do between polls).
#include "core/clock.hpp"
#include "hardware/can/virtual_bus.hpp"
#include "hardware/canopen/cia402/drive_master.hpp"
#include "hardware/canopen/cia402/sim_drive_node.hpp"
#include "test_axes.hpp"

#include <memory>
#include <string>

namespace bws::testing {

inline constexpr int64_t kTickUs = 1000;

template <class Axis>
struct DriveRig {
  explicit DriveRig(uint8_t node_id = 1, Axis axis_in = Axis())
      : axis(axis_in),
        master_port(hub.connect("master")),
        node_port(hub.connect("node")),
        node(*node_port, node_id, axis) {}

  void service() {
    const int64_t t = clock.now_ns() / 1000;
    axis.step((t - last_us) * 1e-6);
    last_us = t;
    node.tick(t);
  }
  void step() {
    clock.advance(kTickUs * 1000);
    service();
  }
  cia402::DriveOptions options(const std::string& name, uint8_t node_id = 1) {
    cia402::DriveOptions o;
    o.name = name;
    o.node_id = node_id;
    o.clock = &clock;
    o.between_polls = [this] { service(); };
    return o;
  }

  SimClock clock;
  can::VirtualBus::Hub hub{&clock};
  Axis axis;
  std::unique_ptr<can::VirtualBus> master_port;
  std::unique_ptr<can::VirtualBus> node_port;
  cia402::SimDriveNode node;
  int64_t last_us = 0;
};

}  // namespace bws::testing
