#pragma once
// A simulated IMU sensor node on a CAN bus: stamps each sample with its own
// device clock (offset, drift, jumps), encodes it (imu_can_frames.hpp) and
// delivers the two frames after a transport delay (a fixed minimum plus
// seeded, one-sided exponential jitter), in order, as a CAN node does.
// Fault injection: dropouts, clock jumps, latency spikes, arbitrary
// (non-unit / NaN) quaternions pass through as given.
//
// Simulation side: sample() and tick() are called by the simulation loop;
// the delivery queue is a std::deque (allocation is fine here, not on the
// engine's control path).

#include "core/rng.hpp"
#include "hardware/can/bus.hpp"

#include <Eigen/Geometry>
#include <cstdint>
#include <deque>

namespace bws::devices {

struct SimImuClock {
  int64_t offset_us = 0;     // device time at engine time 0
  double drift_ppm = 0.0;    // device clock rate error [1e-6]
};

struct SimImuLatency {
  int64_t min_us = 200;          // transport delay floor
  double jitter_mean_us = 500;   // exponential, one-sided
  double spike_probability = 0;  // per sample: an extra delay of spike_us
  int64_t spike_us = 30'000;
};

class SimImuNode {
 public:
  SimImuNode(can::Bus& bus, uint8_t node_id, SimImuClock clock, SimImuLatency latency, Rng rng);

  // The sensor samples q_ws at true (engine) time t_us; delivery is queued.
  void sample(int64_t t_us, const Eigen::Quaterniond& q_ws);
  // Sends every queued frame due by now_us.
  void tick(int64_t now_us);

  void jump_clock(int64_t delta_us) { jump_us_ += delta_us; }
  void drop_next(int samples) { drop_ += samples; }
  // Device time the node stamps at engine time t_us (wrapped to 32 bits on the wire).
  int64_t device_time_us(int64_t t_us) const;
  uint64_t sent_samples() const { return sent_; }

 private:
  struct Queued {
    int64_t due_us;
    can::Frame frame;
  };
  can::Bus& bus_;
  uint8_t node_;
  SimImuClock clock_;
  SimImuLatency latency_;
  Rng rng_;
  int64_t jump_us_ = 0;
  int drop_ = 0;
  uint8_t sequence_ = 0;
  int64_t last_due_us_ = 0;
  uint64_t sent_ = 0;
  std::deque<Queued> queue_;
};

}  // namespace bws::devices
