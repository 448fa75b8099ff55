#pragma once
// The highest (lowest) path the lift can take from a state within its speed,
// acceleration and jerk limits: jerk +j_max (-j_max) until the acceleration
// limit, then held, and eased so that the speed limit is met with zero
// acceleration (bang-bang in jerk). No path within the limits is ever above
// the highest one (below the lowest one) at any time, so a zone edge that the
// highest path cannot stay above is one that no plan can stay above: the start
// is doomed, whatever the planner does (docs/planning.md, "Doomed starts").
//
// Inputs: the start state, the limits, a zone edge as a function of time, a
// window. Output: the smallest clearance over the window, and where it is.
// Used by LiftPlanner (to refuse a doomed start with its reason instead of
// searching the whole budget) and by LiftSession (to size the zone it lowers
// under a start that is already close to the slack zone).

#include "motion/planning/lift_zones.hpp"

#include <functional>

namespace bws::planning {

struct LiftLimits {
  double v_max = 0.0, a_max = 0.0, j_max = 0.0;
};

// How long the check looks ahead: long enough for the lift to turn from full
// speed one way to full speed the other (2 v_max / a_max + 2 a_max / j_max is
// 0.18 s on the reference device), with room for the zone edge to catch up.
constexpr double kEscapeWindowS = 0.5;
// The step of the check (exact constant-jerk integration between steps).
constexpr double kEscapeStepS = 0.001;

struct Clearance {
  double min_m = 0.0;  // smallest clearance over the window [m] (negative: the edge is crossed)
  double t_s = 0.0;    // where it is
};

// The highest path from s at time t (t >= s.t_s).
LiftState highest_path_at(const LiftState& s, const LiftLimits& limits, double t_s);
LiftState lowest_path_at(const LiftState& s, const LiftLimits& limits, double t_s);

// min over t in [s.t_s, s.t_s + window] of highest_path(t) - lower_edge(t).
Clearance clearance_above(const LiftState& s, const LiftLimits& limits,
                          const std::function<double(double)>& lower_edge, double window_s = kEscapeWindowS);
// min over the window of upper_edge(t) - lowest_path(t).
Clearance clearance_below(const LiftState& s, const LiftLimits& limits,
                          const std::function<double(double)>& upper_edge, double window_s = kEscapeWindowS);

}  // namespace bws::planning
