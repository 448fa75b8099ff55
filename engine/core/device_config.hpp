#pragma once
// The device configuration: the validated limits and parameters of one BWS
// robot (lift, harness, treadmill, load cell, CAN nodes, watchdogs). Loaded
// from a JSON file (hardware/devices/*.json), validated when loaded, and owned
// by the supervisor: a script or the console can ask for less, never more.
//
// Every field is SI. The file format is documented in docs/device-config.md;
// `hardware/devices/reference_lift.json` is the reference device the motion
// benchmarks are measured on.

#include <string>

namespace bws {

struct LiftLimits {
  double position_min_m = 0.60;    // lowest allowed harness attachment height [m]
  double position_max_m = 1.60;    // highest [m]
  double speed_max_mps = 0.50;     // [m/s]
  double accel_max_mps2 = 8.0;     // [m/s^2] (following the CoM at 1.2 m/s needs ~0.5 g peaks)
  double jerk_max_mps3 = 300.0;    // [m/s^3]
  double rated_force_n = 1500.0;   // lift drive continuous rating [N]
  double park_position_m = 1.40;   // where the lift waits with no patient [m]
  double end_stop_margin_m = 0.02; // planned moves keep this far from the end stops [m]
};

struct HarnessConfig {
  double force_min_n = 20.0;       // harness force band while a patient is attached [N]
  double force_max_n = 600.0;
  double rest_length_m = 0.45;     // attachment height minus pelvis height at zero harness force [m]
  double slack_margin_m = 0.002;   // planned moves stay this far above the slack point [m] (2 mm = 16 N at 8 kN/m, below the pretension stretch)
  double pretension_n = 40.0;      // harness pretension before walking [N]
};

struct TreadmillLimits {
  double speed_max_mps = 2.0;      // [m/s]
  double accel_max_mps2 = 0.5;     // [m/s^2]
};

struct LoadCellConfig {
  double range_min_n = -200.0;     // readings outside are over/under-range [N]
  double range_max_n = 1500.0;
  double counts_per_n = 20.0;      // amplifier gain [counts/N]
  double stuck_window_s = 0.5;     // a reading that does not change for this long is stuck [s]
  double stuck_tolerance_n = 1e-6; // "does not change" [N]
};

struct WatchdogConfig {
  double imu_stale_s = 0.05;           // no new IMU sample for this long [s]
  double heartbeat_timeout_s = 0.10;   // CANopen heartbeat consumer timeout [s]
  double prediction_timeout_s = 0.30;  // no prediction this long after a cycle ended [s]
  double script_timeout_s = 0.05;      // protocol host silent for this long [s]
  double console_timeout_s = 0.50;     // console link silent during console motion [s]
  double force_stale_s = 0.02;         // no new load-cell reading [s]
};

struct ControlConfig {
  double rate_hz = 1000.0;         // control loop [Hz]
};

struct CanConfig {
  std::string interface = "can0";  // SocketCAN interface name (live), ignored in simulation
  int lift_node = 1;               // CANopen node ids
  int treadmill_node = 2;
  int load_cell_node = 3;
  int imu_first_node = 16;         // five IMU nodes: imu_first_node .. imu_first_node+4
};

struct DeviceConfig {
  std::string name = "reference";  // device name
  std::string source;              // file it came from ("" = built-in)
  LiftLimits lift;
  HarnessConfig harness;
  TreadmillLimits treadmill;
  LoadCellConfig load_cell;
  WatchdogConfig watchdogs;
  ControlConfig control;
  CanConfig can;
};

// Loads and validates. Throws bws::Error naming the file and the key, e.g.
// "devices.json: lift.position_max_m (0.5) must be above lift.position_min_m (0.6)".
DeviceConfig load_device_config(const std::string& path);
// Throws bws::Error naming the first bad field (missing, non-finite, inverted, out of range).
void validate(const DeviceConfig& config);

}  // namespace bws
