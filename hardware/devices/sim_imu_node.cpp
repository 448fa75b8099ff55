#include "hardware/devices/sim_imu_node.hpp"

#include "hardware/devices/imu_can_frames.hpp"

#include <algorithm>
#include <cmath>

namespace bws::devices {

SimImuNode::SimImuNode(can::Bus& bus, uint8_t node_id, SimImuClock clock, SimImuLatency latency, Rng rng)
    : bus_(bus), node_(node_id), clock_(clock), latency_(latency), rng_(rng) {}

int64_t SimImuNode::device_time_us(int64_t t_us) const {
  return clock_.offset_us + jump_us_ + t_us + static_cast<int64_t>(std::llround(t_us * clock_.drift_ppm * 1e-6));
}

void SimImuNode::sample(int64_t t_us, const Eigen::Quaterniond& q_ws) {
  const uint8_t seq = sequence_++;  // a dropped sample still advances the counter
  if (drop_ > 0) {
    --drop_;
    return;
  }
  const ImuFramePair p = encode_imu_sample(node_, q_ws, static_cast<uint32_t>(device_time_us(t_us)), seq);
  double delay = static_cast<double>(latency_.min_us) - latency_.jitter_mean_us * std::log(1.0 - rng_.uniform());
  if (latency_.spike_probability > 0 && rng_.uniform() < latency_.spike_probability) delay += latency_.spike_us;
  // A node's frames leave in order: a delayed frame holds back the ones behind it.
  const int64_t due = std::max(last_due_us_, t_us + static_cast<int64_t>(delay));
  last_due_us_ = due;
  queue_.push_back(Queued{due, p.orientation});
  queue_.push_back(Queued{due, p.timing});
  ++sent_;
}

void SimImuNode::tick(int64_t now_us) {
  while (!queue_.empty() && queue_.front().due_us <= now_us) {
    bus_.send(queue_.front().frame);
    queue_.pop_front();
  }
}

}  // namespace bws::devices
