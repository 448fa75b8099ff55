#include "hardware/simcan/bridge.hpp"

#include "hardware/simcan/sim_frames.hpp"

#include <chrono>
#include <thread>

namespace bws::simcan {

void Bridge::to_outside() {
  can::Frame f;
  while (port_.receive(f)) {
    f.t_us = 0;
    if (outside_.send(f)) ++counters_.to_outside; else ++counters_.to_outside_refused;
  }
}

bool Bridge::from_outside(const SimHandler& on_sim) {
  bool any = false;
  can::Frame f;
  while (outside_.receive(f)) {
    any = true;
    if (is_sim_frame(f)) {
      ++counters_.sim_frames;
      on_sim(f);
    } else {
      to_hub(f);
    }
  }
  return any;
}

void Bridge::to_hub(const can::Frame& f) {
  if (port_.send(f)) ++counters_.to_hub; else ++counters_.to_hub_refused;
}

void idle_pause() { std::this_thread::sleep_for(std::chrono::microseconds(20)); }

}  // namespace bws::simcan
