#include "hardware/canopen/heartbeat_consumer.hpp"

#include "core/error.hpp"
#include "hardware/canopen/cob_id.hpp"
#include "hardware/canopen/nmt.hpp"

namespace bws::canopen {

void HeartbeatConsumer::watch(uint8_t node, int64_t timeout_us) {
  if (!valid_node_id(node)) throw Error("heartbeat consumer: node id " + std::to_string(node) + " is outside 1..127");
  if (timeout_us <= 0)
    throw Error("heartbeat consumer: node " + std::to_string(node) + ": timeout must be > 0 us, got " +
                std::to_string(timeout_us));
  HeartbeatStatus& s = nodes_[node];
  s = HeartbeatStatus{};
  s.watched = true;
  s.timeout_us = timeout_us;
}

void HeartbeatConsumer::arm(int64_t now_us) {
  for (auto& s : nodes_) {
    if (!s.watched) continue;
    s.seen = false;
    s.lost = false;
    s.last_us = now_us;
  }
}

bool HeartbeatConsumer::on_frame(const can::Frame& f, int64_t now_us) {
  if (f.flags != 0 || f.len != 1) return false;
  const CobInfo info = classify_cob_id(f.id);
  if (info.kind != CobKind::Heartbeat) return false;
  HeartbeatStatus& s = nodes_[info.node];
  if (!s.watched) return false;
  s.seen = true;
  s.lost = false;
  s.state = static_cast<uint8_t>(f.data[0] & 0x7F);
  s.last_us = now_us;
  if (s.state == static_cast<uint8_t>(NmtState::BootUp)) ++s.boot_ups;
  return true;
}

int HeartbeatConsumer::update(int64_t now_us) {
  int newly_lost = 0;
  for (auto& s : nodes_) {
    if (!s.watched || s.lost) continue;
    if (now_us - s.last_us > s.timeout_us) {
      s.lost = true;
      ++s.losses;
      ++newly_lost;
    }
  }
  return newly_lost;
}

bool HeartbeatConsumer::any_lost() const {
  for (const auto& s : nodes_)
    if (s.watched && s.lost) return true;
  return false;
}

std::string HeartbeatConsumer::describe(uint8_t node, int64_t now_us) const {
  const HeartbeatStatus& s = status(node);
  const std::string n = "node " + std::to_string(node);
  if (!s.watched) return n + " heartbeat not watched";
  const std::string timeout = "timeout " + std::to_string(s.timeout_us / 1000) + " ms";
  if (!s.lost) {
    const char* st = nmt_state_name(s.state);
    return n + " heartbeat ok" + (s.seen ? std::string(" (") + (st ? st : "unknown state") + ")" : " (waiting)");
  }
  if (!s.seen) return n + " heartbeat lost (never received, " + timeout + ")";
  return n + " heartbeat lost (none for " + std::to_string((now_us - s.last_us) / 1000) + " ms, " + timeout + ")";
}

}  // namespace bws::canopen
