#include "motion/planning/lift_plan.hpp"

#include <algorithm>

namespace bws::planning {

const char* move_kind_name(MoveKind kind) {
  switch (kind) {
    case MoveKind::ParkedToTracking: return "parked_to_tracking";
    case MoveKind::PhaseChange: return "phase_change";
    case MoveKind::ToRest: return "to_rest";
    case MoveKind::RecoveryAfterHold: return "recovery_after_hold";
  }
  return "unknown";
}

LiftState integrate_jerk(const LiftState& s, double j, double dt) {
  LiftState out;
  out.t_s = s.t_s + dt;
  out.z_m = s.z_m + dt * (s.v_mps + dt * (s.a_mps2 / 2.0 + dt * j / 6.0));
  out.v_mps = s.v_mps + dt * (s.a_mps2 + dt * j / 2.0);
  out.a_mps2 = s.a_mps2 + dt * j;
  return out;
}

LiftState JerkSegment::at(double t_s) const {
  return integrate_jerk(LiftState{t0_s, z0_m, v0_mps, a0_mps2}, jerk_mps3, t_s - t0_s);
}

LiftState LiftPlan::at(double t_s) const {
  if (!(t_s > start_s())) return start_state();
  if (t_s >= end_s()) return end_state();
  const auto it = std::upper_bound(segments.begin(), segments.end(), t_s,
                                   [](double t, const JerkSegment& s) { return t < s.t0_s; });
  return (it - 1)->at(t_s);
}

}  // namespace bws::planning
