#pragma once
// LiveRig: the engine's side of a real BWS rig, for `bws run --hw`. The
// CANopen master drivers of the lift, the treadmill and the load cell
// (simcan::MasterSide, the very drivers the simulated CAN rigs run) and the
// receiver of the five IMU streams (devices::ImuCanReceiver) each sit on
// their own endpoint of an in-process hub, which is bridged onto the real
// bus: SocketCAN, or the UDP bridge to a `bws sim-rig` process.
//
// A session sees two ends of it:
//  * the LiveRig itself is the session::PlantLink. There is no physics to
//    advance and no truth to read: advance() moves frames between the hub
//    and the bus and polls the IMU receiver; the truth is NaN (the session
//    scores nothing against it); no fault can be injected.
//  * LiveImuSource (below) is the session::SampleSource: the IMU stream on the
//    session's 100 Hz clock. It has no truth and no insoles.
//
// Time is the wall clock. The session clock starts at the first sample the
// session asks for (t = 0, the start of the standing calibration). The IMU
// receiver emits the tick of time t only output_delay after t, when the
// samples around it have arrived, so the session sample at t holds the
// orientations of t - output_delay (30 ms by default): the sensing latency
// of the live path (docs/hardware.md).
//
// The session thread runs this; nothing here is thread-safe.

#include "core/clock.hpp"
#include "core/device_config.hpp"
#include "hardware/can/bus_spec.hpp"
#include "hardware/can/virtual_bus.hpp"
#include "hardware/devices/imu_can_receiver.hpp"
#include "hardware/simcan/bridge.hpp"
#include "hardware/simcan/master_side.hpp"
#include "session/simulation/plant_link.hpp"
#include "session/simulation/sample_source.hpp"

#include <array>
#include <memory>
#include <string>

namespace bws::live {

class LiveRig final : public session::PlantLink {
 public:
  // Opens the bus (throws bws::Error naming it if it cannot be opened).
  // clock: the wall clock, for the drivers' SDO waits and heartbeat timeouts.
  LiveRig(const DeviceConfig& device, const can::BusSpec& bus, Clock& clock,
          devices::ImuReceiverConfig imu = {});
  ~LiveRig() override;

  // PlantLink: the real world needs no feeding, advancing or truth.
  void on_walker_sample(double, double) override {}
  void advance(double dt_s) override;
  void receive() override;  // the frames that came since the last tick, onto the hub
  double true_harness_force_n() const override;
  double true_pelvis_height_m() const override;
  double true_lift_position_m() const override;
  void inject(const std::string& fault) override;  // always throws: faults are not injected into a live rig
  std::vector<std::string> fault_names() const override { return {}; }
  bool bus_off() const override;
  devices::LiftDrive& lift() override { return master_.lift(); }
  devices::LoadCell& load_cell() override { return master_.load_cell(); }
  devices::TreadmillDrive& treadmill() override { return master_.treadmill(); }

  // The IMU tick for the session sample at session time t_s [s]: the one of
  // t_s - output_delay, or the newest before it; nullptr if none is held.
  // The first call starts the session clock (the wall clock at t_s).
  const devices::ImuTick* imu_tick_for(double t_s);
  int64_t imu_output_delay_us() const { return imu_cfg_.output_delay_us; }

 private:
  void pump();       // frames both ways between the hub and the bus
  void poll_imus();  // drains the IMU endpoint into the receiver (or away, before the session clock starts)
  int64_t session_us() const;

  DeviceConfig device_;
  Clock& clock_;
  devices::ImuReceiverConfig imu_cfg_;
  can::VirtualBus::Hub hub_;
  std::unique_ptr<can::Bus> outside_;
  std::unique_ptr<can::VirtualBus> bridge_port_, imu_port_;
  simcan::Bridge bridge_;
  devices::ImuCanReceiver imu_;
  simcan::MasterSide master_;
  bool session_started_ = false;
  int64_t session_start_ns_ = 0;
  static constexpr int kTicksHeld = 16;
  std::array<devices::ImuTick, kTicksHeld> ticks_{};
  long n_ticks_ = 0;
  uint64_t foreign_sim_frames_ = 0;  // simulation-only frames on a live bus: ignored
};

// The IMU stream of a LiveRig as a session's samples. The rig is made by the
// session (the PlantFactory of live_rig_factory hands it over), so it is
// attached there; next() before that throws.
class LiveImuSource final : public session::SampleSource {
 public:
  // stand_s: the session's standing calibration (the subject stands until
  // then); standing_pelvis_m: the subject's leg length [m].
  LiveImuSource(double stand_s, double standing_pelvis_m) : stand_s_(stand_s), standing_pelvis_m_(standing_pelvis_m) {}
  void attach(LiveRig* rig) { rig_ = rig; }
  bool next(double t_s, session::SourceSample& out) override;
  // The subject walks at the belt speed the session asks for.
  void request_speed(double speed_mps) override { speed_mps_ = speed_mps; }
  double speed_mps() const override { return speed_mps_; }
  double standing_pelvis_m() const override { return standing_pelvis_m_; }
  std::string kind() const override { return "imu_bus"; }
  bool paced_by_world() const override { return true; }
  // The receiver's output delay (ImuReceiverConfig, the one LiveRig uses).
  double sensing_latency_s() const override {
    return static_cast<double>(devices::ImuReceiverConfig{}.output_delay_us) * 1e-6;
  }

 private:
  LiveRig* rig_ = nullptr;
  double stand_s_, standing_pelvis_m_;
  double speed_mps_ = 0.0;
  subject::WalkerSample sample_;
  subject::ImuSimulator::Output imu_;
};

// The session's PlantFactory for `bws run --hw`: builds the LiveRig on this
// bus with the session's device config, and attaches it to source.
session::PlantFactory live_rig_factory(const can::BusSpec& bus, Clock& clock, LiveImuSource& source);

}  // namespace bws::live
