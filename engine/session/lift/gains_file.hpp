#pragma once
// The controller gains file: what `bws identify` writes from an identified
// harness/lift model and `bws simulate --gains` (later `bws run`) reads.
//
//   { "format": "bws-gains-1",
//     "source": "...",                       what was identified (record files or the simulated reference plant)
//     "identified": { "harness_stiffness_npm", "harness_damping_nspm", "delay_s",
//                     "servo_bandwidth_hz", "servo_damping", "harness_rms_residual_n",
//                     "lift_rms_residual_m" },
//     "controller": { "harness_stiffness_npm", "admittance_mass_kg",
//                     "admittance_damping_nspm", "force_filter_hz",
//                     "prediction_feedforward" (optional, 0..1; 0 = classic constant BWS) } }
//
// The controller block is the admittance designed for the identified k
// (motion::admittance_for, docs/motion.md); reading validates it and names
// the file and key on error.

#include "identification/identify.hpp"
#include "motion/bws_controller.hpp"

#include <string>

namespace bws::session {

// The controller gains for an identified plant.
motion::ControllerGains gains_for(const identification::IdentifiedPlant& plant);

void write_gains_file(const std::string& path, const identification::IdentifiedPlant& plant,
                      const motion::ControllerGains& gains, const std::string& source);
// Starts from `base` (e.g. the defaults) and replaces what the file holds.
motion::ControllerGains read_gains_file(const std::string& path, const motion::ControllerGains& base = {});

}  // namespace bws::session
