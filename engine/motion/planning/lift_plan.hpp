#pragma once
// A planned lift move: contiguous constant-jerk segments from the start state
// to the goal state. Piecewise-constant jerk makes position, velocity and
// acceleration continuous (C2) and the jerk bounded by construction.
// Produced by LiftPlanner; read by PlanSampler (control rate) and
// to_lift_plan_message (BWS_LIFT_PLAN).

#include "motion/planning/lift_zones.hpp"

#include <cstdint>
#include <vector>

namespace bws::planning {

// The lift moves that are not cycle tracking.
enum class MoveKind {
  ParkedToTracking,   // parked lift -> first set-point of tracking
  PhaseChange,        // one protocol phase's height band -> the next
  ToRest,             // back to rest at the end of a session
  RecoveryAfterHold,  // from where a hold stopped back to tracking
};
const char* move_kind_name(MoveKind kind);  // "parked_to_tracking", ...

struct JerkSegment {
  double t0_s = 0.0;
  double z0_m = 0.0;
  double v0_mps = 0.0;
  double a0_mps2 = 0.0;
  double jerk_mps3 = 0.0;
  double duration_s = 0.0;

  // Exact state at t (not clamped to the segment).
  LiftState at(double t_s) const;
  LiftState end() const { return at(t0_s + duration_s); }
};

// Exact triple-integrator step: the state after holding `jerk` for `dt` from s.
LiftState integrate_jerk(const LiftState& s, double jerk_mps3, double dt_s);

struct LiftPlan {
  MoveKind kind = MoveKind::PhaseChange;
  uint64_t seed = 0;
  std::vector<JerkSegment> segments;  // non-empty, contiguous in time
  unsigned iterations = 0;            // planner iterations used, over all attempts
  unsigned attempts = 0;              // planning attempts used (restarts + 1)
  size_t planned_segments = 0;        // from the OMPL solution; the rest is the exact final approach

  double start_s() const { return segments.front().t0_s; }
  double end_s() const { return segments.back().t0_s + segments.back().duration_s; }
  double duration_s() const { return end_s() - start_s(); }
  LiftState start_state() const { return segments.front().at(start_s()); }
  LiftState end_state() const { return segments.back().end(); }
  // State at t; before the start the start state, after the end the end state.
  LiftState at(double t_s) const;
};

}  // namespace bws::planning
