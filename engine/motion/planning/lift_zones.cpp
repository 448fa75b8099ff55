#include "motion/planning/lift_zones.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace bws::planning {

std::string format_number(double x) {
  std::ostringstream out;
  out.precision(6);
  out << x;
  return out.str();
}

LiftZones::LiftZones(const DeviceConfig& config, PelvisPath pelvis,
                     std::optional<double> max_stretch_m)
    : config_(config), pelvis_(std::move(pelvis)), max_stretch_m_(max_stretch_m) {
  const auto& l = config_.lift;
  z_min_ = l.position_min_m + l.end_stop_margin_m;
  z_max_ = l.position_max_m - l.end_stop_margin_m;
  v_max_ = l.speed_max_mps;
  a_max_ = l.accel_max_mps2;
  j_max_ = l.jerk_max_mps3;
  if (max_stretch_m_ && !(std::isfinite(*max_stretch_m_) && *max_stretch_m_ > config_.harness.slack_margin_m))
    throw Error("planning: max_stretch_m (" + format_number(*max_stretch_m_) +
                ") must be finite and above harness.slack_margin_m (" +
                format_number(config_.harness.slack_margin_m) + ")");
}

double LiftZones::harness_lower_at(double t_s) const {
  return pelvis_.height_at(t_s) + config_.harness.rest_length_m + config_.harness.slack_margin_m;
}

double LiftZones::harness_upper_at(double t_s) const {
  return pelvis_.height_at(t_s) + config_.harness.rest_length_m + *max_stretch_m_;
}

double LiftZones::lower_at(double t_s) const {
  return has_harness() ? std::max(z_min_, harness_lower_at(t_s)) : z_min_;
}

double LiftZones::upper_at(double t_s) const {
  return has_over_lift() ? std::min(z_max_, harness_upper_at(t_s)) : z_max_;
}

bool LiftZones::contains(const LiftState& s, double margin_z, double margin_v) const {
  // Written as negated "inside" tests so that NaN is never inside.
  if (!(s.z_m >= lower_at(s.t_s) + margin_z && s.z_m <= upper_at(s.t_s) - margin_z)) return false;
  if (!(std::abs(s.v_mps) <= v_max_ - margin_v)) return false;
  return std::abs(s.a_mps2) <= a_max_;
}

std::string LiftZones::violation(const std::string& what, const LiftState& s) const {
  const auto& l = config_.lift;
  const auto& h = config_.harness;
  const std::string z = format_number(s.z_m);
  if (!std::isfinite(s.t_s) || !std::isfinite(s.z_m) || !std::isfinite(s.v_mps) || !std::isfinite(s.a_mps2))
    return what + " state is not finite (t " + format_number(s.t_s) + " s, z " + z + " m, v " +
           format_number(s.v_mps) + " m/s, a " + format_number(s.a_mps2) + " m/s^2)";
  if (s.z_m < z_min_)
    return what + " position " + z + " m is below the lowest allowed " + format_number(z_min_) +
           " m (lift.position_min_m " + format_number(l.position_min_m) + " + lift.end_stop_margin_m " +
           format_number(l.end_stop_margin_m) + ")";
  if (s.z_m > z_max_)
    return what + " position " + z + " m is above the highest allowed " + format_number(z_max_) +
           " m (lift.position_max_m " + format_number(l.position_max_m) + " - lift.end_stop_margin_m " +
           format_number(l.end_stop_margin_m) + ")";
  if (has_harness() && s.z_m < harness_lower_at(s.t_s))
    return what + " position " + z + " m at t " + format_number(s.t_s) +
           " s is below the harness slack limit " + format_number(harness_lower_at(s.t_s)) +
           " m (pelvis " + format_number(pelvis_.height_at(s.t_s)) + " m + harness.rest_length_m " +
           format_number(h.rest_length_m) + " + harness.slack_margin_m " + format_number(h.slack_margin_m) + ")";
  if (has_over_lift() && s.z_m > harness_upper_at(s.t_s))
    return what + " position " + z + " m at t " + format_number(s.t_s) +
           " s is above the over-lift limit " + format_number(harness_upper_at(s.t_s)) + " m (pelvis " +
           format_number(pelvis_.height_at(s.t_s)) + " m + harness.rest_length_m " +
           format_number(h.rest_length_m) + " + max_stretch_m " + format_number(*max_stretch_m_) + ")";
  if (std::abs(s.v_mps) > v_max_)
    return what + " velocity " + format_number(s.v_mps) + " m/s exceeds lift.speed_max_mps " + format_number(v_max_);
  if (std::abs(s.a_mps2) > a_max_)
    return what + " acceleration " + format_number(s.a_mps2) + " m/s^2 exceeds lift.accel_max_mps2 " +
           format_number(a_max_);
  return {};
}

std::string LiftZones::unreachable(const std::string& what, double z_m, double t0_s, double t1_s) const {
  const std::string at_start = violation(what, LiftState{t0_s, z_m, 0.0, 0.0});
  const bool inside_end_stops = z_m >= z_min_ && z_m <= z_max_;  // false for NaN
  if (at_start.empty() || !has_harness() || !inside_end_stops) return at_start;
  // The harness zones move with the pelvis. The pelvis curve is continuous, so it
  // takes every height between its extremes over the horizon: the goal is
  // reachable at some time iff its pelvis band meets [min, max].
  const auto& h = config_.harness;
  const double pelvis_low = pelvis_.min_height(t0_s, t1_s);
  const double pelvis_high = pelvis_.max_height(t0_s, t1_s);
  const double band_high = z_m - h.rest_length_m - h.slack_margin_m;  // pelvis at most this
  const double band_low = has_over_lift() ? z_m - h.rest_length_m - *max_stretch_m_ : -INFINITY;
  if (band_high >= pelvis_low && band_low <= pelvis_high) return {};
  return at_start + "; it stays outside the harness zones over the whole horizon [" + format_number(t0_s) +
         ", " + format_number(t1_s) + "] s (pelvis " + format_number(pelvis_low) + " .. " +
         format_number(pelvis_high) + " m)";
}

}  // namespace bws::planning
