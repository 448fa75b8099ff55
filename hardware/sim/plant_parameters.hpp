#pragma once
// Every physical parameter of the simulated BWS plant (lift drive, harness,
// body, load cell, treadmill belt), with its unit. The equations they enter
// and why the reference values are plausible: docs/plant.md.

#include <cstdint>

namespace bws::sim {

// The lift: drive servo loop, motor, transmission, encoder.
struct LiftParameters {
  double servo_bandwidth_hz = 15.0;    // natural frequency of the drive's position loop [Hz]
  double servo_damping = 0.8;          // damping ratio of the position loop [1]
  double integral_ratio = 0.125;       // integral corner / natural frequency [1]
  double reflected_mass_kg = 40.0;     // carriage + motor rotor reflected through the screw [kg]
  double viscous_n_per_mps = 150.0;    // transmission viscous friction [N s/m]
  double coulomb_n = 30.0;             // transmission Coulomb friction [N]
  double coulomb_smoothing_mps = 1e-3; // Coulomb law regularised as Fc tanh(v / this) [m/s]
  double rated_force_n = 1500.0;       // continuous motor force [N]
  double peak_force_ratio = 3.0;       // peak force = this x rated [1]
  double over_current_s = 0.05;        // force at the peak limit this long -> fault 0x2310 [s]
  double following_error_max_m = 0.02; // |target - position| above this -> fault 0x8611 [m]
  double transport_delay_s = 0.004;    // CSP target arrival -> effect in the servo loop [s]
  double encoder_resolution_m = 1e-6;  // encoder quantum [m]
  double quick_stop_decel_mps2 = 2.0;  // quick-stop deceleration of the simulated device [m/s^2]
};

// The harness: a unilateral spring-damper between attachment point and pelvis.
struct HarnessParameters {
  double stiffness_n_per_m = 8000.0;   // k [N/m]
  double damping_n_per_mps = 400.0;    // c [N s/m]
  double rest_length_m = 0.45;         // L0: attachment minus pelvis height at zero force [m]
};

// The walker's body, coupled to the harness at the pelvis.
struct BodyParameters {
  double mass_kg = 75.0;               // 50 .. 120 kg
  double leg_stiffness_n_per_m = 30000.0;  // vertical leg stiffness around the walker path [N/m]
  double leg_damping_n_per_mps = 1500.0;   // vertical leg damping [N s/m]
  double standing_com_height_m = 0.95;     // walker path before the first walker sample [m]
};

// The harness load cell (the amplifier's counts_per_n and range come from the DeviceConfig).
struct LoadCellParameters {
  double noise_sd_n = 2.0;             // Gaussian noise per reading [N]
  double offset_n = 0.0;               // zero offset added to the true force [N]
  double rate_hz = 1000.0;             // new readings per second [Hz]
};

// The treadmill belt.
struct BeltParameters {
  double time_constant_s = 0.15;       // first-order speed response [s]
  double accel_max_mps2 = 1.0;         // the drive's own acceleration limit [m/s^2]
  double speed_max_mps = 2.5;          // |target| above this -> fault 0x8400 [m/s]
};

struct PlantParameters {
  LiftParameters lift;
  HarnessParameters harness;
  BodyParameters body;
  LoadCellParameters load_cell;
  BeltParameters belt;
  int64_t substep_ns = 100000;         // fixed internal integration step [ns]
  uint64_t seed = 1;                   // seeds the load-cell noise stream

  // The reference plant the motion and identification targets are measured on.
  static PlantParameters reference();
  // Throws bws::Error naming the first bad field and its value.
  void validate() const;
};

}  // namespace bws::sim
