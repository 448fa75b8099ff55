#pragma once
// The simulated lift: the drive's own servo loop, motor force limit,
// transmission and encoder behind sim::PositionAxis (equations: docs/plant.md).
//
// Inputs : CSP targets (set_target) stamped with the plant time at arrival; the
//          harness force on the carriage each sub-step (from the Plant).
// Outputs: encoder position, velocity, fault code; the motor force and the
//          true state for the plant's truth output.
// A target takes effect transport_delay_s after it arrives; the servo follows the
// delayed target sequence interpolated linearly in time, as a CSP drive
// interpolates between SYNC targets. No allocation after construction.

#include "hardware/sim/axis.hpp"
#include "hardware/sim/plant_parameters.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace bws::sim {

// CiA 402 / EMCY error codes the simulated lift raises.
inline constexpr uint16_t kFaultOverCurrent = 0x2310;
inline constexpr uint16_t kFaultFollowingError = 0x8611;

class LiftAxis final : public PositionAxis {
 public:
  LiftAxis(const LiftParameters& p, double initial_position_m);

  // PositionAxis
  void set_enabled(bool on) override;
  bool enabled() const override { return enabled_; }
  void set_target(double position_m, double velocity_ff_mps) override;
  double position_m() const override;
  double velocity_mps() const override { return v_; }
  uint16_t fault_code() const override { return fault_; }
  void clear_fault() override;

  // Plant side. Advances one sub-step of h_s ending at t_ns under the harness force.
  void substep(int64_t t_ns, double h_s, double harness_force_n);
  // Tells the axis the plant time and the current load without moving (construction, enable).
  void hold_load(int64_t t_ns, double harness_force_n);
  // Fault injection: a nonzero code faults the axis now and keeps clear_fault()
  // from succeeding until it is withdrawn with inject_fault(0).
  void inject_fault(uint16_t code);

  double true_position_m() const { return x_; }
  double motor_force_n() const { return motor_force_n_; }
  double demanded_position_m() const { return demand_x_; }  // delayed, interpolated target

 private:
  struct Target {
    int64_t t_ns;
    double x, v;
  };
  void reset_targets(double x);
  void delayed_target(int64_t t_ns, double& x, double& v) const;
  void trip(uint16_t code);
  void preload_integrator(double load_n);

  LiftParameters p_;
  double wn_, zeta_, wi_, peak_n_;
  int64_t delay_ns_;
  std::vector<Target> ring_;  // fixed capacity, allocated once
  size_t head_ = 0;           // index of the newest target
  size_t count_ = 0;
  int64_t t_ns_ = 0;
  double x_, v_ = 0.0;
  double integral_ = 0.0;     // integral of the position error [m s]
  double load_n_ = 0.0;
  double motor_force_n_ = 0.0;
  double demand_x_;
  double saturated_s_ = 0.0;
  bool enabled_ = false;
  uint16_t fault_ = 0;
  uint16_t injected_ = 0;
};

}  // namespace bws::sim
