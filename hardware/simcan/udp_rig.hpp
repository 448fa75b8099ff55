#pragma once
// UdpRig: the engine side of `bws simulate --drive udp:BASE[:SLOT]`. The real
// master drivers (MasterSide) run here on an in-process hub (this process's
// model of the CAN wire), bridged onto the UDP bus; the plant and its nodes
// run in a `bws sim-drive` process (DriveHost) on another slot of that bus.
//
// Lock-step pacing (docs/sim-drive.md): advance(dt) forwards the frames the
// control tick sent (RPDOs, SYNC), then a STEP frame, and waits for the
// drive's ACK of that step; the drive handles the CAN frames that came before
// the STEP, ticks its nodes, advances its plant by dt, sends its answers
// (TPDOs, load-cell frame, heartbeats), TRUTH and the ACK, in that order. So
// the engine never outruns the plant, and the run is deterministic. Blocking
// SDO waits during start-up do the same with a zero plant advance. Every wait
// is bounded (wall clock): a silent drive process ends the session with a
// bws::Error naming the bus.
//
// The session thread blocks here on the network: this is the simulated world's
// side of the PlantLink, not control-thread code.

#include "hardware/can/bus_spec.hpp"
#include "hardware/can/virtual_bus.hpp"
#include "hardware/simcan/bridge.hpp"
#include "hardware/simcan/master_side.hpp"
#include "hardware/simcan/sim_frames.hpp"
#include "session/simulation/plant_link.hpp"

#include <memory>
#include <string>
#include <vector>

namespace bws::simcan {

struct UdpRigOptions {
  int step_timeout_ms = 2000;    // per STEP -> ACK round trip
  int setup_timeout_ms = 5000;   // waiting for a `bws sim-drive` to answer START
  int setup_resend_ms = 50;      // START is repeated (the drive process may still be starting)
};

class UdpRig final : public session::PlantLink {
 public:
  // spec: this process's slot on the UDP bus. Throws bws::Error if the port
  // cannot be bound or no drive process answers within setup_timeout_ms.
  UdpRig(const session::PlantSetup& setup, const can::BusSpec& spec, UdpRigOptions options = {});
  ~UdpRig() override;  // tells the drive process the session ended

  void on_walker_sample(double t_s, double com_height_m) override;
  void advance(double dt_s) override;
  double true_harness_force_n() const override { return truth_.force_mn * 1e-3; }
  double true_pelvis_height_m() const override { return truth_.pelvis_um * 1e-6; }
  double true_lift_position_m() const override { return lift_um_ * 1e-6; }
  void inject(const std::string& fault) override;
  std::vector<std::string> fault_names() const override;
  bool bus_off() const override { return bus_off_; }

  devices::LiftDrive& lift() override { return master_->lift(); }
  devices::LoadCell& load_cell() override { return master_->load_cell(); }
  devices::TreadmillDrive& treadmill() override { return master_->treadmill(); }

  const BridgeCounters& bridge_counters() const { return bridge_.counters(); }
  std::string bus_name() const { return udp_->name(); }

 private:
  void handshake(const session::PlantSetup& setup, const can::BusSpec& spec);
  void exchange(uint16_t plant_advance_us);
  void on_sim_frame(const can::Frame& f);
  void send_outside(const can::Frame& f, const char* what);

  UdpRigOptions opt_;
  SimClock clock_;
  can::VirtualBus::Hub hub_;
  std::unique_ptr<can::VirtualBus> bridge_port_;
  std::unique_ptr<can::Bus> udp_;
  Bridge bridge_;
  std::unique_ptr<MasterSide> master_;
  uint32_t token_ = 0;
  bool ready_ = false;
  uint16_t sequence_ = 0;
  bool acked_ = false;
  int64_t nodes_at_us_ = 0;  // bus time the drive's nodes were last ticked at
  Truth truth_;
  int32_t lift_um_ = 0;
  bool bus_off_ = false;
};

// PlantFactory for `--drive udp:...`: each session gets a UdpRig on this spec.
session::PlantFactory udp_rig_factory(const can::BusSpec& spec, UdpRigOptions options = {});

}  // namespace bws::simcan
