#pragma once
// A LiftPlan as the BWS_LIFT_PLAN message: resampled at uniform times to at
// most lift_plan_t::MAX_POINTS points, first and last exactly at the plan's
// start and end.

#include "bws/lift_plan_t.hpp"
#include "motion/planning/lift_plan.hpp"

#include <cstdint>

namespace bws::planning {

// point_spacing_s: the spacing wanted; a longer plan gets fewer than
// duration/spacing points so that the count stays <= MAX_POINTS.
bws::lift_plan_t to_lift_plan_message(const LiftPlan& plan, int32_t plan_id, int64_t utime,
                                      double point_spacing_s = 0.01);

}  // namespace bws::planning
