#include "hardware/simcan/drive_side.hpp"

#include "core/error.hpp"
#include "hardware/sim/lift_axis.hpp"

#include <algorithm>

namespace bws::simcan {
namespace {

// Drop-outs last long enough to cross every watchdog, as in SimRig (the
// longest, the prediction timeout, is 300 ms; 1000 steps = 1 s at 1 kHz).
constexpr int kDropoutSteps = 1000;
constexpr uint16_t kTreadmillFault = 0x8400;  // velocity / speed controller

uint8_t node_id(int id, const char* what) {
  if (id < 1 || id > 127)
    throw Error(std::string("device config: can.") + what + " " + std::to_string(id) + " is outside 1..127");
  return static_cast<uint8_t>(id);
}

}  // namespace

std::vector<std::string> can_rig_fault_names() {
  std::vector<std::string> names = DriveSide::fault_names();
  names.push_back("bus_off");
  return names;
}

sim::PlantParameters plant_parameters(const session::PlantSetup& setup) {
  sim::PlantParameters p = sim::PlantParameters::reference();
  p.body.mass_kg = setup.body_mass_kg;
  p.body.standing_com_height_m = setup.standing_pelvis_m;
  p.seed = setup.seed;
  return p;
}

DriveSide::DriveSide(can::VirtualBus::Hub& hub, const session::PlantSetup& setup)
    : plant_(plant_parameters(setup), setup.device, setup.initial_lift_m),
      cell_(plant_, setup.device),
      lift_port_(hub.connect("lift_drive")),
      belt_port_(hub.connect("treadmill_drive")),
      cell_port_(hub.connect("load_cell")),
      lift_node_(*lift_port_, node_id(setup.device.can.lift_node, "lift_node"), plant_.lift()),
      belt_node_(*belt_port_, node_id(setup.device.can.treadmill_node, "treadmill_node"), plant_.belt()),
      cell_node_(*cell_port_, node_id(setup.device.can.load_cell_node, "load_cell_node"), cell_) {
  cell_.configure();
  cell_.activate();  // the amplifier streams from power-on; the engine side decides what it trusts
}

void DriveSide::service(int64_t t_us) {
  lift_node_.tick(t_us);
  belt_node_.tick(t_us);
  can::Frame ignored;
  while (cell_port_->receive(ignored)) {
  }  // the load cell only talks
  cell_node_.tick();
}

void DriveSide::step(int64_t t_us, double dt_s) {
  service(t_us);
  if (lift_dropout_steps_ > 0 && --lift_dropout_steps_ == 0) lift_node_.set_drop_tpdo(false);
  plant_.step(dt_s);
}

const std::vector<std::string>& DriveSide::fault_names() {
  static const std::vector<std::string> names = {
      "lift_drive_fault",      "lift_heartbeat_lost", "lift_dropout",       "load_cell_stuck",
      "load_cell_over_range",  "load_cell_stale",     "load_cell_nan",      "load_cell_dropout",
      "treadmill_drive_fault", "treadmill_heartbeat_lost",
  };
  return names;
}

void DriveSide::inject(const std::string& f) {
  auto& sensor = plant_.load_cell().faults();
  if (f == "lift_drive_fault") lift_node_.inject_fault(sim::kFaultOverCurrent);
  else if (f == "lift_heartbeat_lost") lift_node_.set_heartbeat_enabled(false);
  else if (f == "lift_dropout") {
    lift_node_.set_drop_tpdo(true);
    lift_dropout_steps_ = kDropoutSteps;
  } else if (f == "load_cell_stuck") sensor.stuck = true;
  else if (f == "load_cell_over_range") sensor.over_range = true;
  else if (f == "load_cell_stale") sensor.stale = true;
  else if (f == "load_cell_nan") sensor.nan = true;
  else if (f == "load_cell_dropout") cell_.link_faults().dropout_reads = kDropoutSteps;
  else if (f == "treadmill_drive_fault") belt_node_.inject_fault(kTreadmillFault);
  else if (f == "treadmill_heartbeat_lost") belt_node_.set_heartbeat_enabled(false);
  else throw Error("unknown plant fault '" + f + "'");
}

}  // namespace bws::simcan
