#pragma once
// SimRig: the simulated world a `bws simulate` session runs against, without
// a CAN bus: the plant (lift, harness, body, load cell, belt) and the three
// simulated devices straight on it, behind the engine's PlantLink interface
// (engine/session/simulation/plant_link.hpp). Fault names map onto the fault
// switches of the devices and the plant (docs/plant.md).

#include "hardware/sim/plant.hpp"
#include "hardware/sim/sim_lift_drive.hpp"
#include "hardware/sim/sim_load_cell.hpp"
#include "hardware/sim/sim_treadmill_drive.hpp"
#include "session/simulation/plant_link.hpp"

#include <memory>

namespace bws::sim {

class SimRig final : public session::PlantLink {
 public:
  // base: every parameter except the subject's mass, standing height and the
  // seed, which come from the setup.
  SimRig(const session::PlantSetup& setup, const PlantParameters& base = PlantParameters::reference());

  void on_walker_sample(double t_s, double com_height_m) override { plant_.push_walker_sample(t_s, com_height_m); }
  void advance(double dt_s) override { plant_.step(dt_s); }
  double true_harness_force_n() const override { return plant_.harness_force_n(); }
  double true_pelvis_height_m() const override { return plant_.truth().pelvis_height_m; }
  double true_lift_position_m() const override { return plant_.lift().true_position_m(); }
  void inject(const std::string& fault) override;
  std::vector<std::string> fault_names() const override;

  devices::LiftDrive& lift() override { return lift_; }
  devices::LoadCell& load_cell() override { return load_cell_; }
  devices::TreadmillDrive& treadmill() override { return treadmill_; }

  Plant& plant() { return plant_; }

 private:
  static PlantParameters parameters(const session::PlantSetup& setup, PlantParameters p);

  Plant plant_;
  SimLiftDrive lift_;
  SimLoadCell load_cell_;
  SimTreadmillDrive treadmill_;
};

std::unique_ptr<session::PlantLink> make_sim_rig(const session::PlantSetup& setup);

}  // namespace bws::sim
