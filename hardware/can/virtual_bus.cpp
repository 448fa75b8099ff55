#include "hardware/can/virtual_bus.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"

#include <algorithm>
#include <mutex>
#include <optional>
#include <vector>

namespace bws::can {
namespace detail {

// One endpoint's receive ring and counters. Guarded by the hub mutex: a send
// touches every other endpoint's ring, so one lock for the wire is simplest
// and the critical sections are a few copies long.
struct EndpointCore {
  std::string name;
  std::vector<Frame> ring;
  size_t head = 0, size = 0;
  bool bus_off = false;
  VirtualBusCounters counters;
  FrameRejects rejects;

  bool push(const Frame& f) {
    if (size == ring.size()) return false;
    ring[(head + size) % ring.size()] = f;
    ++size;
    return true;
  }
  bool pop(Frame& f) {
    if (size == 0) return false;
    f = ring[head];
    head = (head + 1) % ring.size();
    --size;
    return true;
  }
};

struct HubCore {
  mutable std::mutex mutex;
  const Clock* clock = nullptr;
  size_t capacity = 0;
  bool bus_off = false;
  bool keep_sender_stamps = false;
  std::vector<std::shared_ptr<EndpointCore>> endpoints;
  double drop_p = 0.0, corrupt_p = 0.0;
  std::optional<Rng> rng;
};

}  // namespace detail

VirtualBus::Hub::Hub(const Clock* clock, size_t queue_capacity)
    : core_(std::make_shared<detail::HubCore>()) {
  if (queue_capacity == 0) throw Error("VirtualBus::Hub: queue_capacity must be > 0");
  core_->clock = clock;
  core_->capacity = queue_capacity;
}

VirtualBus::Hub::~Hub() {
  // Endpoints that outlive the hub keep the core alive but must not use the
  // clock, which may be gone with the hub's owner.
  std::lock_guard<std::mutex> lock(core_->mutex);
  core_->clock = nullptr;
}

std::unique_ptr<VirtualBus> VirtualBus::Hub::connect(const std::string& name) {
  auto ep = std::make_shared<detail::EndpointCore>();
  ep->name = name;
  ep->ring.resize(core_->capacity);
  {
    std::lock_guard<std::mutex> lock(core_->mutex);
    core_->endpoints.push_back(ep);
  }
  return std::unique_ptr<VirtualBus>(new VirtualBus(core_, ep));
}

size_t VirtualBus::Hub::endpoints() const {
  std::lock_guard<std::mutex> lock(core_->mutex);
  return core_->endpoints.size();
}

void VirtualBus::Hub::set_bus_off(bool off) {
  std::lock_guard<std::mutex> lock(core_->mutex);
  core_->bus_off = off;
}

void VirtualBus::Hub::keep_sender_stamps(bool keep) {
  std::lock_guard<std::mutex> lock(core_->mutex);
  core_->keep_sender_stamps = keep;
}

void VirtualBus::Hub::set_random_faults(double drop_probability, double corrupt_probability, uint64_t seed) {
  if (!(drop_probability >= 0.0 && drop_probability <= 1.0))
    throw Error("VirtualBus::Hub: drop probability must be in [0, 1], got " + std::to_string(drop_probability));
  if (!(corrupt_probability >= 0.0 && corrupt_probability <= 1.0))
    throw Error("VirtualBus::Hub: corrupt probability must be in [0, 1], got " +
                std::to_string(corrupt_probability));
  std::lock_guard<std::mutex> lock(core_->mutex);
  core_->drop_p = drop_probability;
  core_->corrupt_p = corrupt_probability;
  core_->rng.emplace(seed);
}

VirtualBus::VirtualBus(std::shared_ptr<detail::HubCore> hub, std::shared_ptr<detail::EndpointCore> self)
    : hub_(std::move(hub)), self_(std::move(self)) {}

VirtualBus::~VirtualBus() {
  std::lock_guard<std::mutex> lock(hub_->mutex);
  auto& eps = hub_->endpoints;
  eps.erase(std::remove(eps.begin(), eps.end(), self_), eps.end());
}

std::string VirtualBus::name() const { return "virtual:" + self_->name; }

bool VirtualBus::send(const Frame& frame) {
  std::lock_guard<std::mutex> lock(hub_->mutex);
  const FrameFault fault = check_outgoing(frame);
  if (fault != FrameFault::None) {
    self_->rejects.count(fault, fault == FrameFault::LengthOver8 ? frame.len : frame.id);
    ++self_->counters.send_refused;
    return false;
  }
  if (hub_->bus_off || self_->bus_off) {
    ++self_->counters.send_refused;
    return false;
  }
  Frame delivered = frame;
  if (!(hub_->keep_sender_stamps && frame.t_us != 0)) delivered.t_us = hub_->clock ? hub_->clock->now_ns() / 1000 : 0;
  for (auto& ep : hub_->endpoints) {
    if (ep == self_ || ep->bus_off) continue;
    Frame copy = delivered;
    if (hub_->rng) {
      if (hub_->drop_p > 0.0 && hub_->rng->uniform() < hub_->drop_p) {
        ++ep->counters.dropped;
        continue;
      }
      if (hub_->corrupt_p > 0.0 && copy.len > 0 && hub_->rng->uniform() < hub_->corrupt_p) {
        const uint64_t bit = hub_->rng->next_u64() % (8u * copy.len);
        copy.data[bit / 8] = static_cast<uint8_t>(copy.data[bit / 8] ^ (1u << (bit % 8)));
        ++ep->counters.corrupted;
      }
    }
    if (!ep->push(copy)) ++ep->counters.overflows;
  }
  ++self_->counters.sent;
  return true;
}

bool VirtualBus::receive(Frame& frame) {
  std::lock_guard<std::mutex> lock(hub_->mutex);
  if (self_->bus_off || hub_->bus_off) return false;
  if (!self_->pop(frame)) return false;
  ++self_->counters.received;
  return true;
}

BusState VirtualBus::state() const {
  std::lock_guard<std::mutex> lock(hub_->mutex);
  return (self_->bus_off || hub_->bus_off) ? BusState::BusOff : BusState::Active;
}

void VirtualBus::set_bus_off(bool off) {
  std::lock_guard<std::mutex> lock(hub_->mutex);
  self_->bus_off = off;
  // A controller that goes bus-off loses what it had not yet read.
  if (off) self_->head = self_->size = 0;
}

VirtualBusCounters VirtualBus::counters() const {
  std::lock_guard<std::mutex> lock(hub_->mutex);
  return self_->counters;
}

FrameRejects VirtualBus::rejects() const {
  std::lock_guard<std::mutex> lock(hub_->mutex);
  return self_->rejects;
}

size_t VirtualBus::queued() const {
  std::lock_guard<std::mutex> lock(hub_->mutex);
  return self_->size;
}

}  // namespace bws::can
