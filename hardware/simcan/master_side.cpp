#include "hardware/simcan/master_side.hpp"

#include "hardware/canopen/cob_id.hpp"

#include <cmath>
#include <utility>

namespace bws::simcan {
namespace {

cia402::DriveOptions options(const char* name, int node, Clock& clock, const DeviceConfig& device,
                             const std::function<void()>& service, int64_t sync_period_us) {
  cia402::DriveOptions o;
  o.name = name;
  o.node_id = static_cast<uint8_t>(node);  // range-checked by the driver (the node side checked it first)
  o.clock = &clock;
  o.between_polls = service;
  o.heartbeat_timeout_s = device.watchdogs.heartbeat_timeout_s;
  o.sync_period_us = sync_period_us;
  o.heartbeat_time_ms = MasterSide::kHeartbeatTimeMs;
  return o;
}

}  // namespace

MasterSide::MasterSide(can::VirtualBus::Hub& hub, Clock& clock, const DeviceConfig& device,
                       std::function<void()> service)
    : clock_(clock),
      service_(std::move(service)),
      rig_port_(hub.connect("rig")),
      lift_port_(hub.connect("lift_master")),
      belt_port_(hub.connect("treadmill_master")),
      cell_port_(hub.connect("load_cell_master")),
      lift_drive_(*lift_port_, options("lift", device.can.lift_node, clock, device, service_,
                                       std::llround(1e6 / device.control.rate_hz))),
      belt_(*belt_port_, options("treadmill", device.can.treadmill_node, clock, device, service_, 0)),
      cell_(*cell_port_, static_cast<uint8_t>(device.can.load_cell_node), clock, device.watchdogs.force_stale_s),
      lift_(lift_drive_, [this] { first_feedback(); }) {}

void MasterSide::first_feedback() {
  constexpr int64_t kMs = 1'000'000;
  for (int ms = 0; ms <= kHeartbeatTimeMs; ++ms) {
    clock_.sleep_until(clock_.now_ns() + kMs);  // a SimClock jumps, the wall clock waits
    service_();
  }
  can::Frame sync;
  sync.id = canopen::kSyncCobId;
  sync.len = 0;
  rig_port_->send(sync);
  service_();
}

void MasterSide::drain_rig_port() {
  can::Frame ignored;
  while (rig_port_->receive(ignored)) {
  }
}

}  // namespace bws::simcan
