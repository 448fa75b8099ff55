#include "motion/planning/escape_path.hpp"

#include "motion/planning/lift_plan.hpp"

#include <algorithm>
#include <cmath>

namespace bws::planning {
namespace {

// One step h of the upward bang-bang path (the downward one is its mirror).
// The jerk is the largest that still lets the speed limit be met with zero
// acceleration: while a > 0 the speed still grows by a^2 / (2 j) when the
// acceleration is taken down at full jerk, so the ramp-down starts when
// v + a^2 / (2 j) reaches v_max. At the 1 ms step the limits are met to within
// j h (acceleration) and j h^3 / 6 = 5e-8 m (position): far inside every
// margin that uses this path.
LiftState step_up(const LiftState& s, const LiftLimits& l, double h) {
  const double coast = s.a_mps2 > 0.0 ? s.a_mps2 * s.a_mps2 / (2.0 * l.j_max) : 0.0;
  double jerk = s.v_mps + coast >= l.v_max ? -l.j_max : s.a_mps2 >= l.a_max ? 0.0 : l.j_max;
  if (jerk < 0.0 && s.a_mps2 <= 0.0) jerk = 0.0;  // at the speed limit: cruise
  LiftState n = integrate_jerk(s, jerk, h);
  n.a_mps2 = std::clamp(n.a_mps2, jerk < 0.0 ? 0.0 : -l.a_max, l.a_max);
  n.v_mps = std::min(n.v_mps, l.v_max);
  return n;
}

LiftState mirror(const LiftState& s) { return LiftState{s.t_s, -s.z_m, -s.v_mps, -s.a_mps2}; }

LiftState path_at(const LiftState& s, const LiftLimits& l, double t_s, bool up) {
  LiftState x = up ? s : mirror(s);
  while (x.t_s < t_s) x = step_up(x, l, std::min(kEscapeStepS, t_s - x.t_s));
  return up ? x : mirror(x);
}

Clearance clearance(const LiftState& s, const LiftLimits& l, const std::function<double(double)>& edge,
                    double window_s, bool up) {
  LiftState x = up ? s : mirror(s);
  Clearance c{up ? x.z_m - edge(x.t_s) : edge(x.t_s) + x.z_m, x.t_s};
  const auto n = static_cast<long>(std::ceil(window_s / kEscapeStepS));
  for (long k = 0; k < n; ++k) {
    x = step_up(x, l, kEscapeStepS);
    const double gap = up ? x.z_m - edge(x.t_s) : edge(x.t_s) + x.z_m;  // mirrored: z = -x.z
    if (gap < c.min_m) c = {gap, x.t_s};
  }
  return c;
}

}  // namespace

LiftState highest_path_at(const LiftState& s, const LiftLimits& limits, double t_s) {
  return path_at(s, limits, t_s, true);
}

LiftState lowest_path_at(const LiftState& s, const LiftLimits& limits, double t_s) {
  return path_at(s, limits, t_s, false);
}

Clearance clearance_above(const LiftState& s, const LiftLimits& limits,
                          const std::function<double(double)>& lower_edge, double window_s) {
  return clearance(s, limits, lower_edge, window_s, true);
}

Clearance clearance_below(const LiftState& s, const LiftLimits& limits,
                          const std::function<double(double)>& upper_edge, double window_s) {
  return clearance(s, limits, upper_edge, window_s, false);
}

}  // namespace bws::planning
