#pragma once
// What a simulated session needs of the simulated world beyond the devices
// (engine/core/devices.hpp): feeding it the walker's kinematic pelvis path,
// advancing its physics, reading its truth for scoring, and injecting faults.
// hardware/sim implements it (directly on the plant, or with the drives behind
// a CAN bus); the engine never depends on hardware/ (DESIGN.md §4).

#include "core/devices.hpp"

#include "core/device_config.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace bws::session {

class PlantLink {
 public:
  virtual ~PlantLink() = default;
  // One walker sample (100 Hz): the pelvis height the legs would produce unsupported.
  virtual void on_walker_sample(double t_s, double com_height_m) = 0;
  // Advances the simulated world by dt_s (the control period).
  virtual void advance(double dt_s) = 0;
  // Called just before each control tick reads the devices: a world on a real
  // bus brings in what arrived since the last tick, so that a tick that runs
  // late still sees the newest readings (and does not take a late tick for
  // silent devices). A simulated world has delivered everything in advance().
  virtual void receive() {}
  // Truth, for scoring only (never fed back into control).
  virtual double true_harness_force_n() const = 0;
  virtual double true_pelvis_height_m() const = 0;
  virtual double true_lift_position_m() const = 0;
  // Fault injection by name (fault_names() lists them); throws bws::Error for an unknown name.
  virtual void inject(const std::string& fault) = 0;
  virtual std::vector<std::string> fault_names() const = 0;
  virtual bool bus_off() const { return false; }

  // The simulated devices, as the engine sees them.
  virtual devices::LiftDrive& lift() = 0;
  virtual devices::LoadCell& load_cell() = 0;
  virtual devices::TreadmillDrive& treadmill() = 0;
};

// How a simulated session asks for its plant: the subject's body and where
// the lift starts, so the world begins in a consistent state.
struct PlantSetup {
  DeviceConfig device;
  double body_mass_kg = 75.0;
  double standing_pelvis_m = 0.95;  // the walker's standing pelvis height [m]
  double initial_lift_m = 1.4;      // lift position at t = 0 (brake on) [m]
  uint64_t seed = 1;                // load-cell noise and other plant randomness
};
using PlantFactory = std::function<std::unique_ptr<PlantLink>(const PlantSetup&)>;

}  // namespace bws::session
