#pragma once
// Dense check of a plan against the device limits and the harness zones,
// written from DeviceConfig directly (not through LiftZones), so the planner's
// own zone code is not checking itself.

#include "core/device_config.hpp"
#include "motion/planning/lift_planner.hpp"

#include <cmath>
#include <optional>
#include <sstream>
#include <string>

namespace bws::planning::test {

// Empty if every sample every dt (and every segment joint) is inside; else the first problem.
inline std::string dense_violation(const LiftPlan& plan, const DeviceConfig& c, const MoveRequest& r,
                                   double dt = 1e-3, double tol = 1e-9) {
  std::ostringstream why;
  why.precision(9);
  const auto& l = c.lift;
  const auto& h = c.harness;
  for (size_t i = 0; i < plan.segments.size(); ++i) {
    const JerkSegment& s = plan.segments[i];
    if (!(std::abs(s.jerk_mps3) <= l.jerk_max_mps3 + tol) || !(s.duration_s > 0.0)) {
      why << "segment " << i << " jerk " << s.jerk_mps3 << " duration " << s.duration_s;
      return why.str();
    }
    if (i > 0) {
      const LiftState e = plan.segments[i - 1].end();
      if (std::abs(e.t_s - s.t0_s) > tol || std::abs(e.z_m - s.z0_m) > tol || std::abs(e.v_mps - s.v0_mps) > tol ||
          std::abs(e.a_mps2 - s.a0_mps2) > 1e-7) {
        why << "discontinuity at segment " << i << " (t " << s.t0_s << ")";
        return why.str();
      }
    }
  }
  const int n = static_cast<int>(std::ceil(plan.duration_s() / dt));
  for (int k = 0; k <= n; ++k) {
    const double t = std::min(plan.start_s() + k * dt, plan.end_s());
    const LiftState s = plan.at(t);
    auto fail = [&](const char* what, double value, double limit) {
      why << what << " at t " << t << ": " << value << " vs limit " << limit;
      return why.str();
    };
    if (s.z_m < l.position_min_m + l.end_stop_margin_m - tol) return fail("below end stop zone", s.z_m, l.position_min_m + l.end_stop_margin_m);
    if (s.z_m > l.position_max_m - l.end_stop_margin_m + tol) return fail("above end stop zone", s.z_m, l.position_max_m - l.end_stop_margin_m);
    if (std::abs(s.v_mps) > l.speed_max_mps + tol) return fail("speed", s.v_mps, l.speed_max_mps);
    if (std::abs(s.a_mps2) > l.accel_max_mps2 + tol) return fail("acceleration", s.a_mps2, l.accel_max_mps2);
    if (!r.pelvis.empty()) {
      const double slack = r.pelvis.height_at(t) + h.rest_length_m + h.slack_margin_m;
      if (s.z_m < slack - tol) return fail("harness slack", s.z_m, slack);
      if (r.max_stretch_m) {
        const double over = r.pelvis.height_at(t) + h.rest_length_m + *r.max_stretch_m;
        if (s.z_m > over + tol) return fail("over-lift", s.z_m, over);
      }
    }
  }
  const LiftState a = plan.start_state(), e = plan.end_state();
  if (std::abs(a.t_s - r.start.t_s) > tol || std::abs(a.z_m - r.start.z_m) > tol ||
      std::abs(a.v_mps - r.start.v_mps) > tol || std::abs(a.a_mps2 - r.start.a_mps2) > tol)
    return "plan does not begin at the start state";
  if (std::abs(e.z_m - r.goal.z_m) > 1e-9 || std::abs(e.v_mps - r.goal.v_mps) > 1e-9 ||
      std::abs(e.a_mps2 - r.goal.a_mps2) > 1e-8) {
    why << "plan ends at z " << e.z_m << " v " << e.v_mps << " a " << e.a_mps2 << ", not at the goal";
    return why.str();
  }
  return {};
}

}  // namespace bws::planning::test
