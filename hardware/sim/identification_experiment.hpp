#pragma once
// Identification experiments on the simulated plant: a standing subject in the
// harness, the lift commanded through its CSP axis with a position step or an
// exponential sine sweep, recorded at the 1 kHz control rate into a
// ResponseRecord (encoder, load cell with its noise, pelvis height from the
// simulation's truth, the stand-in for a motion-capture marker).

#include "hardware/sim/plant_parameters.hpp"
#include "identification/response_record.hpp"

namespace bws::sim {

struct Experiment {
  sim::PlantParameters plant = sim::PlantParameters::reference();
  double support_force_n = 300.0;  // static harness force the lift starts at [N]
  double settle_s = 1.0;           // enabled and holding before the record starts [s]
  double lead_s = 0.2;             // record time before the excitation starts [s]
  bool with_pelvis = true;         // record the pelvis height
  // Step
  double step_m = 0.005;
  double step_record_s = 1.2;
  // Sweep: f0 -> f1 exponentially over sweep_s, amplitude min(A0, a_max / w^2)
  double sweep_f0_hz = 0.5, sweep_f1_hz = 20.0, sweep_s = 5.0;
  double sweep_amplitude_m = 0.01, sweep_accel_mps2 = 5.0;
};

// The lift height at which the standing subject's harness carries support_force_n.
double lift_height_for_support(const sim::PlantParameters& p, double support_force_n);

identification::ResponseRecord run_step(const Experiment& e);
identification::ResponseRecord run_sweep(const Experiment& e);

}  // namespace bws::sim
