#pragma once
// A healthy session around one Supervisor, stepped in simulated time: every
// tick feeds fresh IMU samples, fresh drive feedback with heartbeats, a load
// cell that carries ~300 N with seeded noise (so it is never "stuck"), and a
// protocol-host heartbeat. A test switches one feed off (or injects a fault)
// and steps on, exactly as a simulated device would.
#include "core/device_config.hpp"
#include "core/rng.hpp"
#include "session/supervisor/supervisor.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace bws::supervisor::test {

class Rig {
 public:
  explicit Rig(const DeviceConfig& c = DeviceConfig{}, uint64_t seed = 7)
      : config(c), sup(c), rng(seed), period_us(static_cast<int64_t>(1e6 / c.control.rate_hz)) {
    in.t_us = 1'000'000;  // sessions need not start at t = 0
    in.lift.state = devices::DriveState::OperationEnabled;
    in.treadmill.state = devices::DriveState::OperationEnabled;
    feed();
  }

  // Which feeds are alive; a test turns one off to starve its watchdog.
  std::array<bool, kNumSegments> imu_alive{true, true, true, true, true};
  bool lift_alive = true;
  bool treadmill_alive = true;
  bool force_alive = true;
  bool force_frozen = false;  // fresh readings, but always the same value
  bool script_alive = true;
  int force_every = 1;        // a fresh load-cell reading every n ticks

  void step() {
    in.t_us += period_us;
    feed();
  }
  // The control loop itself stalls: no tick for `us`, then the next tick
  // (one period later) sees whatever the feeds deliver by then.
  void stall(int64_t us) { in.t_us += us; }
  // Steps until t_us reaches `t_end_us`, recording the first tick at which the state left `from`.
  int64_t run_until(int64_t t_end_us) {
    int64_t changed = -1;
    const SafeState from = sup.state();
    while (in.t_us < t_end_us) {
      step();
      if (changed < 0 && sup.state() != from) changed = in.t_us;
    }
    return changed;
  }
  std::vector<Transition> drain() {
    std::vector<Transition> out;
    Transition t;
    while (sup.pop_transition(t)) out.push_back(t);
    return out;
  }

  DeviceConfig config;
  Supervisor sup;
  SupervisorInputs in;
  Rng rng;
  int64_t period_us;
  int64_t tick_count = 0;

 private:
  void feed() {
    const int64_t t = in.t_us;
    for (int s = 0; s < kNumSegments; ++s)
      if (imu_alive[s]) in.imu_last_sample_us[s] = t;
    in.lift.fresh = lift_alive;
    if (lift_alive) in.lift.t_us = t;
    in.treadmill.fresh = treadmill_alive;
    if (treadmill_alive) in.treadmill.t_us = t;
    in.force.fresh = force_alive && tick_count % force_every == 0;
    if (in.force.fresh) {
      in.force.t_us = t;
      if (!force_frozen) in.force.force_n = rng.normal(300.0, 2.0);
    }
    if (script_alive) in.script_heartbeat_us = t;
    sup.tick(in);
    ++tick_count;
    in.operator_stop = in.operator_pause = in.operator_resume = false;  // requests are one-tick events
  }
};

}  // namespace bws::supervisor::test
