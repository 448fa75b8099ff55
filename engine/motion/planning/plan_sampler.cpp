#include "motion/planning/plan_sampler.hpp"

#include "core/error.hpp"

namespace bws::planning {

PlanSampler::PlanSampler(const LiftPlan& plan) : plan_(&plan) { BWS_DEMAND(!plan.segments.empty()); }

LiftState PlanSampler::sample(double t_s) {
  const auto& segs = plan_->segments;
  finished_ = t_s >= plan_->end_s();
  if (finished_) return plan_->end_state();
  if (!(t_s > plan_->start_s())) {  // before the start, or NaN
    cursor_ = 0;
    return plan_->start_state();
  }
  if (t_s < segs[cursor_].t0_s) cursor_ = 0;  // went backwards: walk again from the start
  while (cursor_ + 1 < segs.size() && t_s >= segs[cursor_ + 1].t0_s) ++cursor_;
  return segs[cursor_].at(t_s);
}

}  // namespace bws::planning
