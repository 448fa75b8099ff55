#pragma once
// CanRig: the simulated world of a `bws simulate --drive virtual` session,
// with the drives behind a CAN bus. The engine sees the REAL master drivers
// (MasterSide: CanLiftDrive, CanTreadmillDrive, CanLoadCell) on one side of an
// in-process can::VirtualBus::Hub; the other side is the plant with its
// simulated CiA 402 and load-cell nodes (DriveSide). Everything runs on the
// session thread: advance(dt) lets the nodes handle the frames the control
// tick sent (RPDOs, SYNC) and answer (TPDOs, load-cell frames, heartbeats),
// then steps the plant; the blocking configure()/activate() of the drivers
// pump the nodes from the SDO client's between-polls hook.
//
// The rig keeps its own SimClock (the bus time): it advances with advance()
// and while the drivers wait on SDO answers during start-up.
//
// Faults: those of SimRig (DriveSide::fault_names()) plus "bus_off" (the
// whole wire goes bus-off; bus_off() reports it to the session).

#include "hardware/can/virtual_bus.hpp"
#include "hardware/simcan/drive_side.hpp"
#include "hardware/simcan/master_side.hpp"
#include "session/simulation/plant_link.hpp"

#include <memory>
#include <string>
#include <vector>

namespace bws::simcan {

class CanRig final : public session::PlantLink {
 public:
  explicit CanRig(const session::PlantSetup& setup);

  void on_walker_sample(double t_s, double com_height_m) override { drive_.push_walker_sample(t_s, com_height_m); }
  void advance(double dt_s) override;
  double true_harness_force_n() const override { return drive_.true_harness_force_n(); }
  double true_pelvis_height_m() const override { return drive_.true_pelvis_height_m(); }
  double true_lift_position_m() const override { return drive_.true_lift_position_m(); }
  void inject(const std::string& fault) override;
  std::vector<std::string> fault_names() const override;
  bool bus_off() const override { return bus_off_; }

  devices::LiftDrive& lift() override { return master_.lift(); }
  devices::LoadCell& load_cell() override { return master_.load_cell(); }
  devices::TreadmillDrive& treadmill() override { return master_.treadmill(); }

  DriveSide& drive_side() { return drive_; }
  MasterSide& master_side() { return master_; }
  const SimClock& clock() const { return clock_; }

 private:
  void service() { drive_.service(clock_.now_ns() / 1000); }

  SimClock clock_;
  can::VirtualBus::Hub hub_;
  DriveSide drive_;
  MasterSide master_;
  bool bus_off_ = false;
};

std::unique_ptr<session::PlantLink> make_can_rig(const session::PlantSetup& setup);

}  // namespace bws::simcan
