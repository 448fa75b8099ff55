#pragma once
// FreeRig: a whole simulated rig on its own clock, for `bws sim-rig`
// (docs/hardware.md): the plant with its CiA 402 lift and treadmill nodes and
// its load-cell node (DriveSide), plus the virtual walker seen by five
// simulated IMU nodes (devices::SimImuNode), all on an in-process hub bridged
// onto an outside bus. To the engine on that bus (`bws run --hw`) it is the
// real rig: CAN frames only, no simulation-only frames, no lock-step.
//
// The walker stands (as a subject does for the standing calibration) until
// the belt moves faster than start_walking_mps, then walks at the belt's
// speed, held within the walker's 0.4..1.8 m/s, and stands again 1 s after
// the belt has stopped (so one sim-rig serves session after session); its
// pelvis path moves the harness as in every simulated rig. Each IMU node has its own device clock
// (seeded offset and drift) and transport jitter, so the engine's receiver
// aligns real-looking streams. The walker itself runs ahead on its own thread
// (walker_feed.hpp), so that its slow steps never pause the devices.
//
// Simulation-side code: it allocates; the caller paces step() on the wall clock.

#include "core/device_config.hpp"
#include "core/mounting.hpp"
#include "hardware/can/virtual_bus.hpp"
#include "hardware/devices/sim_imu_node.hpp"
#include "hardware/simcan/bridge.hpp"
#include "hardware/simcan/drive_side.hpp"
#include "hardware/simcan/walker_feed.hpp"

#include <array>
#include <cstdint>
#include <memory>

namespace bws::simcan {

struct FreeRigOptions {
  DeviceConfig device;
  subject::WalkerConfig walker;  // body, profile; stand_s and speed are the rig's to set
  subject::ImuErrorModel imu = subject::ImuErrorModel::measurement_default();
  MountingConfig mounting = MountingConfig::paper_default();
  devices::SimImuLatency imu_latency;
  double imu_drift_ppm = 20.0;  // each node's clock rate error, seeded within +-this
  double start_walking_mps = 0.05;
  uint64_t seed = 1;
};

class FreeRig {
 public:
  static constexpr int64_t kStepUs = 1000;  // one step of rig time
  // Throws bws::Error for an invalid walker, device config or plant.
  FreeRig(can::Bus& outside, const FreeRigOptions& options);
  ~FreeRig();

  // One millisecond of rig time, ending at t_us (t_us advances by kStepUs per call).
  void step(int64_t t_us);

  bool walking() const { return walking_; }
  double belt_speed_mps();
  uint64_t imu_samples_sent() const;
  uint64_t sim_frames_ignored() const { return sim_frames_ignored_; }
  uint64_t walker_underruns() const { return feed_.underruns(); }  // samples the walker was late with

 private:
  void sample(int64_t t_us);  // 100 Hz: walker, pelvis path, IMU samples
  FreeRigOptions opt_;
  can::VirtualBus::Hub hub_;
  std::unique_ptr<can::VirtualBus> port_;
  WalkerFeed feed_;  // before side_: the plant starts from the walker's body
  DriveSide side_;
  Bridge bridge_;
  std::array<std::unique_ptr<can::VirtualBus>, kNumSegments> imu_ports_;
  std::array<std::unique_ptr<devices::SimImuNode>, kNumSegments> imu_nodes_;
  FedSample last_{};            // the walker's latest sample (repeated if the feed is late)
  bool walking_ = false;        // what the rig has told the walker
  double belt_stopped_s_ = -1;  // rig time the belt stopped while walking (-1: it moves)
  int64_t last_sample_us_ = -1;
  uint64_t sim_frames_ignored_ = 0;
};

// The setup a FreeRig's plant starts from: the walker's body, the lift parked
// with the harness just taut (as a simulated session's plant starts).
session::PlantSetup free_rig_setup(const FreeRigOptions& options, const subject::BodyGeometry& body);

}  // namespace bws::simcan
