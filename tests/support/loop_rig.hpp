#pragma once
// A LiftLoop on the simulated plant, drives configured and enabled, at 1 kHz:
// the loop-level tests' rig (no session, no walker). run(ticks, on_view)
// ticks the loop, advances the plant and drains the message ring, handing
// every message or record to `on_view`.
#include "hardware/sim/sim_rig.hpp"
#include "session/lift/lift_loop.hpp"
#include "support/plant_devices.hpp"

#include <functional>

namespace bws::test {

struct LoopRig {
  static session::PlantSetup setup_for_tests() {
    session::PlantSetup s;
    s.standing_pelvis_m = 0.935;
    s.initial_lift_m = 0.935 + s.device.harness.rest_length_m + 0.01;
    return s;
  }
  static session::LiftLoopConfig config_for(const session::PlantSetup& s) {
    session::LiftLoopConfig c;
    c.device = s.device;
    return c;
  }

  session::PlantSetup setup = setup_for_tests();
  sim::SimRig rig{setup};
  control::MessageRing ring{1 << 14, 4096, control::MessageRing::WhenFull::Drop};
  session::LiftLoop loop{config_for(setup), rig.lift(), rig.load_cell(), rig.treadmill(), ring};
  int64_t t_us = 0;

  // Enables the drives and starts the loop with `first` as its request; the
  // IMU and prediction watchdogs are fed "alive" (no sensing side here).
  void start(const session::LiftDemand& first) {
    start_devices(rig);
    loop.assume_imus_alive(true);
    loop.assume_predictions_alive(true);
    loop.request(first);
    loop.start(0);
  }

  void run(int ticks, const std::function<void(const control::MessageRing::View&)>& on_view = {}) {
    for (int i = 0; i < ticks; ++i) {
      t_us += 1000;
      loop.tick(t_us);
      rig.advance(1e-3);
      control::MessageRing::View v;
      while (ring.peek(v)) {
        if (on_view) on_view(v);
        ring.release();
      }
    }
  }
};

}  // namespace bws::test
