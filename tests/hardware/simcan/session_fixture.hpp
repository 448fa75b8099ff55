#pragma once
// A short constant-BWS `bws simulate` session against a chosen plant, as the
// CLI runs it: healthy walker at 1 m/s, 3 s standing, no CoM model.
#include "core/clock.hpp"
#include "session/simulation/simulate.hpp"
#include "support/temp_dir.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace bws::testing {

inline constexpr double kGravity = 9.81;

struct SessionRun {
  session::SimulateSummary summary;
  nlohmann::json lift() const { return summary.lift; }
};

inline SessionRun run_constant_bws(const session::PlantFactory& plant, double duration_s,
                                   const std::vector<std::string>& faults = {}, uint64_t seed = 3) {
  test::TempDir out("bws-simcan");
  session::SimulateOptions o;
  o.duration_s = duration_s;
  o.seed = seed;
  o.out_dir = out.path().string();
  session::LiftSessionOptions lift;
  lift.strategy = session::Strategy::ConstantBws;
  lift.support_ratio = 0.2;
  lift.make_plant = plant;
  for (const auto& f : faults) lift.faults.push_back(session::parse_scheduled_fault(f));
  o.lift = lift;
  SimClock clock;
  SessionRun r;
  r.summary = session::run_simulation(o, clock, 1765540800);
  return r;
}

}  // namespace bws::testing
