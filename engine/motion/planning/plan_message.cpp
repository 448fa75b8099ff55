#include "motion/planning/plan_message.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>

namespace bws::planning {

bws::lift_plan_t to_lift_plan_message(const LiftPlan& plan, int32_t plan_id, int64_t utime,
                                      double point_spacing_s) {
  if (!(point_spacing_s > 0.0))
    throw Error("lift plan message: point_spacing_s (" + format_number(point_spacing_s) + ") must be > 0");
  bws::lift_plan_t msg{};
  msg.utime = utime;
  msg.plan_id = plan_id;
  msg.start_s = plan.start_s();
  const double duration = plan.duration_s();
  const int max_points = bws::lift_plan_t::MAX_POINTS;
  const double wanted = std::ceil(duration / point_spacing_s) + 1.0;
  const int count = duration > 0.0 ? static_cast<int>(std::clamp(wanted, 2.0, double(max_points))) : 1;
  msg.count = count;
  for (int i = 0; i < count; ++i) {
    // The last point is taken at the end itself, not at start + sum of steps.
    const double t = i + 1 == count ? plan.end_s() : plan.start_s() + duration * i / (count - 1);
    const LiftState s = plan.at(t);
    msg.t_s[i] = t - plan.start_s();
    msg.position_m[i] = s.z_m;
    msg.velocity_mps[i] = s.v_mps;
  }
  return msg;
}

}  // namespace bws::planning
