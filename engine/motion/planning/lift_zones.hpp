#pragma once
// The allowed region of a planned lift move over time (t, z, ż, z̈):
//  - the end stops: z within [position_min + end_stop_margin, position_max - end_stop_margin];
//  - speed |ż| <= speed_max, acceleration |z̈| <= accel_max (jerk is bounded by the
//    planner's control range, jerk_max);
//  - HARNESS-SLACK: z(t) >= pelvis(t) + rest_length + slack_margin while a patient is
//    attached, so the harness never goes slack;
//  - optional OVER-LIFT: z(t) <= pelvis(t) + rest_length + max_stretch, so the harness
//    force stays in band.
// Inputs: the validated DeviceConfig, the predicted pelvis path (empty = no patient),
// the optional stretch limit. Output: membership tests and messages that name the
// value and the limit that it breaks.

#include "core/device_config.hpp"
#include "motion/planning/pelvis_path.hpp"

#include <optional>
#include <string>

namespace bws::planning {

struct LiftState {
  double t_s = 0.0;     // session time [s]
  double z_m = 0.0;     // harness attachment height [m]
  double v_mps = 0.0;   // velocity [m/s]
  double a_mps2 = 0.0;  // acceleration [m/s^2]
};

class LiftZones {
 public:
  LiftZones(const DeviceConfig& config, PelvisPath pelvis, std::optional<double> max_stretch_m);

  double z_min() const { return z_min_; }
  double z_max() const { return z_max_; }
  double v_max() const { return v_max_; }
  double a_max() const { return a_max_; }
  double j_max() const { return j_max_; }
  bool has_harness() const { return !pelvis_.empty(); }
  bool has_over_lift() const { return has_harness() && max_stretch_m_.has_value(); }
  const PelvisPath& pelvis() const { return pelvis_; }

  // Position bounds at time t, end stops and harness zones together.
  double lower_at(double t_s) const;
  double upper_at(double t_s) const;

  // True if s lies inside the region shrunk by margin_z [m] and margin_v [m/s]
  // (the planner's allowance for what happens between its checks).
  bool contains(const LiftState& s, double margin_z = 0.0, double margin_v = 0.0) const;

  // Empty if s is inside (no margins); otherwise why not, naming `what`
  // ("start", "goal"), the value and the limit, e.g. "start position 0.5 m is
  // below the lowest allowed 0.62 m (lift.position_min_m 0.6 + lift.end_stop_margin_m 0.02)".
  std::string violation(const std::string& what, const LiftState& s) const;

  // Empty if a position z lies inside the end stops and, at some time in
  // [t0, t1], inside the harness zones; otherwise why not (for goals, whose
  // arrival time is free).
  std::string unreachable(const std::string& what, double z_m, double t0_s, double t1_s) const;

 private:
  double harness_lower_at(double t_s) const;
  double harness_upper_at(double t_s) const;

  DeviceConfig config_;
  PelvisPath pelvis_;
  std::optional<double> max_stretch_m_;
  double z_min_, z_max_, v_max_, a_max_, j_max_;
};

// Shortest round-trip-safe text for a number in messages ("0.62", "1e-05").
std::string format_number(double x);

}  // namespace bws::planning
