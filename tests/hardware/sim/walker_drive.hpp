#pragma once
// Test helper: steps the plant at 1 kHz with the virtual walker's CoM path
// pushed one 100 Hz sample ahead, and a lift law chosen by the test.

#include "hardware/sim/plant.hpp"
#include "subject/walker.hpp"

#include <cmath>
#include <vector>

namespace bws::sim::test {

struct WalkTrace {
  std::vector<double> t, force, pelvis, walker, lift;
};

// Runs total_s of walking; lift_law(plant, walker_h, walker_hdot) sets the lift target each tick.
template <typename LiftLaw>
WalkTrace walk(Plant& plant, subject::VirtualWalker& walker, double total_s, LiftLaw&& lift_law) {
  WalkTrace tr;
  const subject::WalkerSample* next = &walker.step();
  plant.push_walker_sample(next->t_s, next->com_height_m);
  double prev_h = next->com_height_m, prev_t = next->t_s;
  next = &walker.step();
  plant.push_walker_sample(next->t_s, next->com_height_m);
  double hdot = (next->com_height_m - prev_h) / (next->t_s - prev_t);
  const auto ticks = static_cast<long>(std::lround(total_s * 1000.0));
  for (long i = 0; i < ticks; ++i) {
    if (i > 0 && i % 10 == 0) {
      prev_h = next->com_height_m;
      prev_t = next->t_s;
      next = &walker.step();
      plant.push_walker_sample(next->t_s, next->com_height_m);
      hdot = (next->com_height_m - prev_h) / (next->t_s - prev_t);
    }
    const PlantTruth s = plant.truth();
    lift_law(plant, s.walker_height_m, hdot);
    tr.t.push_back(s.t_s);
    tr.force.push_back(plant.load_cell().latest().force_n);
    tr.pelvis.push_back(s.pelvis_height_m);
    tr.walker.push_back(s.walker_height_m);
    tr.lift.push_back(s.lift_position_m);
    plant.step(1e-3);
  }
  return tr;
}

}  // namespace bws::sim::test
