#pragma once
// Streams a LiftPlan at the control rate as (z, ż, z̈) set-points for cyclic
// synchronous position. Called per control tick: no heap allocation, no
// exceptions, O(1) amortised for increasing times (a cursor walks the
// segments; a jump backwards searches). Before the plan starts it gives the
// start state, after it ends the end state (finished() turns true), so the
// caller hands over to tracking at plan.end_s().

#include "motion/planning/lift_plan.hpp"

#include <cstddef>

namespace bws::planning {

class PlanSampler {
 public:
  // The plan must outlive the sampler and not change while it is used.
  explicit PlanSampler(const LiftPlan& plan);

  LiftState sample(double t_s);
  bool finished() const { return finished_; }

 private:
  const LiftPlan* plan_;
  size_t cursor_ = 0;
  bool finished_ = false;
};

}  // namespace bws::planning
