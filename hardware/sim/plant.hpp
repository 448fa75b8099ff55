#pragma once
// The simulated BWS plant: lift (sim::PositionAxis), harness, the walker's
// body at the pelvis, load cell and treadmill belt (sim::VelocityAxis),
// stepped with an explicit dt. Equations and parameters: docs/plant.md.
//
// Inputs : lift targets and belt speed through the axes; the walker's kinematic
//          pelvis path h_w(t) (push_walker_sample, 100 Hz, interpolated here);
//          step(dt) with 0 < dt <= 1 ms.
// Outputs: the axes' encoder/velocity/fault, the load cell's latest reading,
//          and the true state (truth()).
// Time is kept in integer nanoseconds and integrated with a fixed sub-step
// (PlantParameters::substep_ns); a remainder shorter than a sub-step is carried
// to the next step() call, so slicing the same time differently gives the same
// trajectory on the sub-step grid (state lags the caller's time by < 1 sub-step).
// step() and push_walker_sample() do not allocate.

#include "core/device_config.hpp"
#include "hardware/sim/belt_axis.hpp"
#include "hardware/sim/lift_axis.hpp"
#include "hardware/sim/load_cell_sensor.hpp"
#include "hardware/sim/plant_parameters.hpp"

#include <array>
#include <cstddef>
#include <cstdint>

namespace bws::sim {

struct PlantTruth {
  double t_s = 0.0;
  double lift_position_m = 0.0;    // true carriage position [m]
  double lift_velocity_mps = 0.0;
  double motor_force_n = 0.0;
  double pelvis_height_m = 0.0;    // z_p [m]
  double pelvis_velocity_mps = 0.0;
  double walker_height_m = 0.0;    // h_w(t), the unsupported kinematic path [m]
  double harness_force_n = 0.0;    // true harness force [N]
  double belt_speed_mps = 0.0;
};

class Plant {
 public:
  // Starts at rest in static equilibrium: lift at initial_lift_position_m with the
  // brake on, the subject standing at body.standing_com_height_m (set it to the
  // walker's first sample to start without a jolt). Throws
  // bws::Error for invalid parameters or device config.
  Plant(const PlantParameters& params, const DeviceConfig& device, double initial_lift_position_m);

  // Advances the plant by dt_s (0 < dt_s <= 1 ms). Throws bws::Error otherwise (a caller bug).
  void step(double dt_s);
  // One walker sample of the kinematic pelvis path. Times must increase; push
  // each sample no later than its own time (one sample ahead gives a lag-free
  // interpolation). Beyond the newest sample the path holds its value.
  // Throws bws::Error for a non-finite or non-increasing sample.
  void push_walker_sample(double t_s, double com_height_m);

  LiftAxis& lift() { return lift_; }
  const LiftAxis& lift() const { return lift_; }
  BeltAxis& belt() { return belt_; }
  const BeltAxis& belt() const { return belt_; }
  LoadCellSensor& load_cell() { return load_cell_; }
  const LoadCellSensor& load_cell() const { return load_cell_; }

  int64_t t_ns() const { return t_ns_; }
  double t_s() const { return static_cast<double>(t_ns_) * 1e-9; }
  PlantTruth truth() const;
  double harness_force_n() const;  // true force from the current state
  const PlantParameters& parameters() const { return p_; }

 private:
  struct PathSample {
    double t_s, h_m;
  };
  void substep();
  void walker_path(double t_s, double& h, double& hdot) const;
  void pelvis(double& z, double& zdot) const;

  PlantParameters p_;
  LiftAxis lift_;
  BeltAxis belt_;
  LoadCellSensor load_cell_;
  int64_t t_ns_ = 0;
  int64_t pending_ns_ = 0;       // caller time not yet integrated (< one sub-step)
  int64_t next_reading_ns_ = 0;  // load-cell sample clock
  double dev_ = 0.0, dev_rate_ = 0.0;  // pelvis minus walker path, and its rate
  std::array<PathSample, 8> path_{};  // ring of the newest walker samples
  size_t path_head_ = 0, path_count_ = 0;
};

}  // namespace bws::sim
