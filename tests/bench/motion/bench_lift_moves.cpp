// Planning time of the lift moves as the session makes them (LiftSession:
// the zones, pelvis forecast and start state of a real simulated session, not
// hand-made scenarios): for each move kind, over N session seeds, the median,
// p90 and max wall-clock time of LiftPlanner::plan (the plan log's plan_ms:
// OMPL set-up, solve and final approach, on the session thread, one thread),
// the iterations used, restarts and failures. Target (issue "motion"):
// median <= 20 ms. A program that prints figures, not a test.
//
//   bench_lift_moves [seeds=50] [model=engine/estimation/models/default.bwsm]
//
// Two sessions per seed on the simulated rig (SimClock, as fast as possible):
//   A: VCHA with the default LSTM, height offset 10 -> 40 mm at 8 s
//      (parked_to_tracking, phase_change, to_rest);
//   B: constant BWS r 0.4, operator pause at 7 s, resume at 9 s
//      (parked_to_tracking, recovery_after_hold, to_rest).

#include "core/clock.hpp"
#include "core/error.hpp"
#include "hardware/sim/sim_rig.hpp"
#include "session/simulation/simulate.hpp"
#include "support/schedule_driver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace {

using namespace bws;

using Step = test::ScheduledRequest;
using test::ScheduleDriver;

nlohmann::json run(const std::string& out_dir, uint64_t seed, session::Strategy strategy, double r,
                   std::vector<Step> steps, std::vector<std::string> faults, const std::string& model) {
  session::SimulateOptions sim;
  sim.duration_s = 20.0;
  sim.rest_s = 3.0;
  sim.seed = seed;
  sim.out_dir = out_dir;
  sim.model_path = model;
  sim.lift = test::sim_rig_lift(strategy, r, faults);
  ScheduleDriver driver(std::move(steps), 12.0);
  sim.driver = &driver;
  SimClock clock;
  const session::SimulateSummary summary = session::run_simulation(sim, clock, 1765540800);
  std::filesystem::remove_all(summary.session_dir);  // only the plan log is needed
  return summary.lift["plan_log"];
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<size_t>(pos);
  return i + 1 < v.size() ? v[i] + (pos - static_cast<double>(i)) * (v[i + 1] - v[i]) : v.back();
}

struct Figures {
  std::vector<double> ms, iterations;
  int restarts = 0, failures = 0;
  std::string first_failure;
};

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 50;
  const std::string model = argc > 2 ? argv[2] : BWS_DEFAULT_MODEL;
  if (seeds < 1) {
    std::fprintf(stderr, "bench_lift_moves: seeds (%s) must be >= 1\n", argv[1]);
    return 2;
  }
  char tmpl[] = "/tmp/bws-bench-lift-moves-XXXXXX";
  if (!mkdtemp(tmpl)) {
    std::perror("bench_lift_moves: mkdtemp");
    return 2;
  }
  const std::string out = tmpl;
  std::map<std::string, Figures> by_kind;
  const auto wall0 = std::chrono::steady_clock::now();
  try {
    for (int s = 1; s <= seeds; ++s) {
      const auto seed = static_cast<uint64_t>(s);
      const nlohmann::json a =
          run(out, seed, session::Strategy::Vcha, 0.4,
              {{0.0, [](session::LiftSession& l) { l.set_height_offset(0.01); }},
               {8.0, [](session::LiftSession& l) { l.set_height_offset(0.04); }}},
              {}, model);
      const nlohmann::json b =
          run(out, seed, session::Strategy::ConstantBws, 0.4, {}, {"operator_pause@7", "operator_resume@9"}, "");
      for (const nlohmann::json* log : {&a, &b})
        for (const auto& p : *log) {
          Figures& f = by_kind[p["kind"].get<std::string>()];
          if (p.contains("error")) {
            if (f.failures++ == 0) f.first_failure = "seed " + std::to_string(s) + ": " + p["error"].get<std::string>();
            continue;
          }
          f.ms.push_back(p["plan_ms"].get<double>());
          f.iterations.push_back(p["iterations"].get<double>());
          f.restarts += p["attempts"].get<int>() > 1;
        }
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_lift_moves: %s\n", e.what());
    std::filesystem::remove_all(out);
    return 1;
  }
  std::filesystem::remove_all(out);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  std::printf("%d session seeds x 2 sessions (%.1f s wall); planning time = LiftPlanner::plan, wall, one thread\n",
              seeds, wall_s);
  std::printf("%-22s %6s %8s %8s %8s %10s %10s %8s %8s\n", "move", "plans", "med_ms", "p90_ms", "max_ms", "med_iters",
              "max_iters", "restarts", "failures");
  std::vector<double> all;
  int failures = 0;
  for (const char* kind : {"parked_to_tracking", "phase_change", "to_rest", "recovery_after_hold"}) {
    const Figures& f = by_kind[kind];
    all.insert(all.end(), f.ms.begin(), f.ms.end());
    failures += f.failures;
    std::printf("%-22s %6zu %8.2f %8.2f %8.2f %10.0f %10.0f %8d %8d\n", kind, f.ms.size() + f.failures,
                quantile(f.ms, 0.5), quantile(f.ms, 0.9), quantile(f.ms, 1.0), quantile(f.iterations, 0.5),
                quantile(f.iterations, 1.0), f.restarts, f.failures);
    if (!f.first_failure.empty()) std::printf("  first failure: %s\n", f.first_failure.c_str());
  }
  std::printf("%-22s %6zu %8.2f %8.2f %8.2f %10s %10s %8s %8d\n", "all", all.size() + failures, quantile(all, 0.5),
              quantile(all, 0.9), quantile(all, 1.0), "", "", "", failures);
  return failures == 0 ? 0 : 1;
}
