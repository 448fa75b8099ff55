// OMPL planning time per transition for the four move kinds on the reference
// device, over many seeds: median, p90 and max of the wall time of
// LiftPlanner::plan (OMPL setup + solve + final approach), with the plans'
// iterations, durations and path length (integral of |ż| over |Δz|, 1 = no
// detour). Target: median <= 20 ms. A program that prints figures, not a test.
//
//   bench_planning [seeds=50] [planner=all|RRT|KPIECE1|SST] [control_samples] [goal_bias]
//                  [goal_tolerance_z_m] [goal_tolerance_v_mps] [goal_tolerance_a_mps2]
//                  (defaults: PlannerOptions{})

#include "motion/planning/lift_planner.hpp"
#include "motion/planning/plan_checks.hpp"
#include "motion/planning/scenarios.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

using namespace bws::planning;

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  return i + 1 < v.size() ? v[i] + (pos - i) * (v[i + 1] - v[i]) : v.back();
}

double path_ratio(const LiftPlan& plan, const MoveRequest& r) {
  double length = 0.0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const double t0 = plan.start_s() + plan.duration_s() * k / n;
    length += std::abs(plan.at(t0 + plan.duration_s() / n).z_m - plan.at(t0).z_m);
  }
  return length / std::max(std::abs(r.goal.z_m - r.start.z_m), 1e-9);
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 50;
  const std::string which = argc > 2 ? argv[2] : "all";
  const bws::DeviceConfig config;
  const auto& moves = test::four_moves();
  std::printf("%-8s %-20s %8s %8s %8s %8s %8s %8s %7s %7s\n", "planner", "move", "med_ms", "p90_ms", "max_ms",
              "iters", "dur_s", "path", "fails", "retried");
  for (PlannerKind kind : {PlannerKind::RRT, PlannerKind::KPIECE1, PlannerKind::SST}) {
    if (which != "all" && which != planner_kind_name(kind)) continue;
    PlannerOptions options;
    options.planner = kind;
    if (argc > 3) options.control_samples = static_cast<unsigned>(std::atoi(argv[3]));
    if (argc > 4) options.goal_bias = std::atof(argv[4]);
    if (argc > 5) options.goal_tolerance_z_m = std::atof(argv[5]);
    if (argc > 6) options.goal_tolerance_v_mps = std::atof(argv[6]);
    if (argc > 7) options.goal_tolerance_a_mps2 = std::atof(argv[7]);
    const LiftPlanner planner(config, options);
    std::vector<double> all_ms;
    for (const auto& sc : moves) {
      std::vector<double> ms, iters, durations, ratios;
      int failures = 0, retried = 0;
      for (int s = 0; s < seeds; ++s) {
        const auto t0 = std::chrono::steady_clock::now();
        try {
          const LiftPlan plan = planner.plan(sc.request, 1000 + static_cast<uint64_t>(s));
          const auto t1 = std::chrono::steady_clock::now();
          ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
          iters.push_back(plan.iterations);
          retried += plan.attempts > 1;
          durations.push_back(plan.duration_s());
          ratios.push_back(path_ratio(plan, sc.request));
          if (!test::dense_violation(plan, config, sc.request).empty()) ++failures;
        } catch (const bws::Error& e) {
          ++failures;
          std::fprintf(stderr, "%s\n", e.what());
        }
      }
      if (ms.empty()) continue;
      all_ms.insert(all_ms.end(), ms.begin(), ms.end());
      std::printf("%-8s %-20s %8.2f %8.2f %8.2f %8.0f %8.3f %8.2f %7d %7d\n", planner_kind_name(kind), sc.name.c_str(),
                  quantile(ms, 0.5), quantile(ms, 0.9), quantile(ms, 1.0), quantile(iters, 0.5),
                  quantile(durations, 0.5), quantile(ratios, 0.5), failures, retried);
    }
    if (!all_ms.empty())
      std::printf("%-8s %-20s %8.2f %8.2f %8.2f\n", planner_kind_name(kind), "all", quantile(all_ms, 0.5),
                  quantile(all_ms, 0.9), quantile(all_ms, 1.0));
  }
  return 0;
}
