#include "hardware/sim/sim_rig.hpp"

#include "core/error.hpp"

namespace bws::sim {
namespace {

// Fault name -> what it switches. Dropouts last long enough to cross every
// watchdog (the longest, the prediction timeout, is 300 ms at 1 kHz reads).
constexpr int kDropoutReads = 1000;
constexpr const char* kFaults[] = {
    "lift_drive_fault",       "lift_heartbeat_lost", "lift_dropout",       "load_cell_stuck",
    "load_cell_over_range",   "load_cell_stale",     "load_cell_nan",      "load_cell_dropout",
    "treadmill_drive_fault",  "treadmill_heartbeat_lost",
};

}  // namespace

PlantParameters SimRig::parameters(const session::PlantSetup& setup, PlantParameters p) {
  p.body.mass_kg = setup.body_mass_kg;
  p.body.standing_com_height_m = setup.standing_pelvis_m;
  p.seed = setup.seed;
  return p;
}

SimRig::SimRig(const session::PlantSetup& setup, const PlantParameters& base)
    : plant_(parameters(setup, base), setup.device, setup.initial_lift_m),
      lift_(plant_, setup.device),
      load_cell_(plant_, setup.device),
      treadmill_(plant_, setup.device) {}

void SimRig::inject(const std::string& f) {
  if (f == "lift_drive_fault") lift_.inject_drive_fault(kFaultOverCurrent);
  else if (f == "lift_heartbeat_lost") lift_.link_faults().heartbeat_lost = true;
  else if (f == "lift_dropout") lift_.link_faults().dropout_reads = kDropoutReads;
  else if (f == "load_cell_stuck") load_cell_.sensor_faults().stuck = true;
  else if (f == "load_cell_over_range") load_cell_.sensor_faults().over_range = true;
  else if (f == "load_cell_stale") load_cell_.sensor_faults().stale = true;
  else if (f == "load_cell_nan") load_cell_.sensor_faults().nan = true;
  else if (f == "load_cell_dropout") load_cell_.link_faults().dropout_reads = kDropoutReads;
  else if (f == "treadmill_drive_fault") treadmill_.inject_drive_fault(0x8400);
  else if (f == "treadmill_heartbeat_lost") treadmill_.link_faults().heartbeat_lost = true;
  else throw Error("unknown plant fault '" + f + "'");
}

std::vector<std::string> SimRig::fault_names() const { return {std::begin(kFaults), std::end(kFaults)}; }

std::unique_ptr<session::PlantLink> make_sim_rig(const session::PlantSetup& setup) {
  return std::make_unique<SimRig>(setup);
}

}  // namespace bws::sim
