#pragma once
// The exact final approach of a planned move. OMPL's goal is a region (the
// tree cannot hit a 3-D state exactly); this closes the last gap: from a state
// near the goal, three constant-jerk segments of equal duration T reach the
// goal (z, ż, z̈) exactly. For a fixed T the end state is affine in the three
// jerks, so they are the solution of a 3x3 linear system (Eigen). Durations
// T = k * step for k = 1 .. max_steps are tried shortest first; the first whose
// jerks are within j_max and whose states pass `valid` at every step is taken.

#include "motion/planning/lift_plan.hpp"

#include <array>
#include <functional>
#include <optional>

namespace bws::planning {

struct FinalApproachSettings {
  double j_max_mps3 = 60.0;
  double step_s = 0.01;   // duration grid and validity-check spacing [s]
  int max_steps = 20;     // longest T = max_steps * step_s
};

// goal.t_s is ignored (arrival time is free). Returns nothing if no T works.
std::optional<std::array<JerkSegment, 3>> final_approach(
    const LiftState& from, const LiftState& goal, const FinalApproachSettings& settings,
    const std::function<bool(const LiftState&)>& valid);

}  // namespace bws::planning
