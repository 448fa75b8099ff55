#pragma once
// The device side of a simulated BWS rig on a CAN bus: the plant
// (hardware/sim/plant.hpp) with a simulated CiA 402 node in front of the lift
// axis and one in front of the belt axis, and the load-cell node publishing
// SimLoadCell's readings, each on its own endpoint of a VirtualBus hub (as
// each real device has its own CAN controller). Used in-process by CanRig and
// in the `bws sim-drive` process by DriveHost.
//
// Time: the nodes run on a node clock the caller passes to service()/step();
// the plant advances only in step(). A step ticks the nodes first (they take
// the RPDOs of the SYNC they see and answer with TPDOs of the state at the
// start of the period, as a drive samples at SYNC), then integrates the plant.
//
// Faults (fault_names()) are injected the way the fault shows on a real
// rig: drive faults through the node's fault code (EMCY, fault state), lost
// heartbeats by the node going silent, drop-outs as TPDOs / load-cell frames
// that are not sent, sensor faults on the plant's load-cell sensor.
// Simulation-side code: it allocates (the CANopen dictionary does).

#include "core/device_config.hpp"
#include "hardware/can/virtual_bus.hpp"
#include "hardware/canopen/cia402/sim_drive_node.hpp"
#include "hardware/devices/load_cell_can.hpp"
#include "hardware/sim/plant.hpp"
#include "hardware/sim/sim_load_cell.hpp"
#include "session/simulation/plant_link.hpp"

#include <memory>
#include <string>
#include <vector>

namespace bws::simcan {

class DriveSide {
 public:
  DriveSide(can::VirtualBus::Hub& hub, const session::PlantSetup& setup);

  // The nodes handle what the bus brought and answer, at node time t_us.
  void service(int64_t t_us);
  // service(t_us), then the plant advances by dt_s (0 < dt_s <= 1 ms).
  void step(int64_t t_us, double dt_s);
  void push_walker_sample(double t_s, double height_m) { plant_.push_walker_sample(t_s, height_m); }

  // Throws bws::Error naming the fault if it is not one of fault_names().
  void inject(const std::string& fault);
  static const std::vector<std::string>& fault_names();

  double true_harness_force_n() const { return plant_.harness_force_n(); }
  double true_pelvis_height_m() const { return plant_.truth().pelvis_height_m; }
  double true_lift_position_m() const { return plant_.lift().true_position_m(); }

  sim::Plant& plant() { return plant_; }
  cia402::SimDriveNode& lift_node() { return lift_node_; }
  cia402::SimDriveNode& treadmill_node() { return belt_node_; }

 private:
  sim::Plant plant_;
  sim::SimLoadCell cell_;
  std::unique_ptr<can::VirtualBus> lift_port_, belt_port_, cell_port_;
  cia402::SimDriveNode lift_node_;
  cia402::SimDriveNode belt_node_;
  devices::LoadCellCanNode cell_node_;
  int lift_dropout_steps_ = 0;  // > 0: lift TPDOs are not sent for this many more steps
};

// The fault names of both CAN rigs: DriveSide::fault_names() and "bus_off".
std::vector<std::string> can_rig_fault_names();

// The plant parameters of a setup (reference plant with the subject's body and seed),
// the same as SimRig's, so both rigs simulate the same world.
sim::PlantParameters plant_parameters(const session::PlantSetup& setup);

}  // namespace bws::simcan
