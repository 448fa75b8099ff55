#pragma once
// Plans the lift moves that are not cycle tracking (parked -> tracking, phase
// -> phase, back to rest, recovery after a hold) with OMPL.
//
// Inputs: the validated DeviceConfig (limits), a MoveRequest (start state, goal
// state, predicted pelvis path, optional over-lift stretch) and a seed derived
// from the session seed. Output: a LiftPlan of constant-jerk segments that keeps
// every limit and zone of LiftZones at every instant, reaches the goal exactly,
// and depends only on the inputs and the seed (bit for bit). The search is
// bounded by an iteration budget and stops at the first exact solution; it
// never looks at the wall clock.
//
// Refusals (bws::Error): non-finite inputs; a start outside the zones or a goal
// outside them over the whole horizon (the message names the value and the
// limit); a pelvis path that does not cover the start; no solution within the
// iteration budget (the message names the budget: attempts x iterations).

#include "core/device_config.hpp"
#include "motion/planning/lift_plan.hpp"
#include "motion/planning/pelvis_path.hpp"

#include <cstdint>
#include <optional>

namespace bws::planning {

enum class PlannerKind { RRT, KPIECE1, SST };  // ompl::control planners
const char* planner_kind_name(PlannerKind kind);

struct MoveRequest {
  MoveKind kind = MoveKind::PhaseChange;
  LiftState start;        // t_s: when the move starts (session clock)
  LiftState goal;         // t_s is ignored: the arrival time is free
  PelvisPath pelvis;      // predicted pelvis height; empty = no patient attached
  std::optional<double> max_stretch_m;  // over-lift zone: z <= pelvis + rest + this
  double max_duration_s = 4.0;          // horizon; also ends where the pelvis path ends
};

struct PlannerOptions {
  PlannerKind planner = PlannerKind::SST;  // see docs/planning.md for why
  unsigned max_iterations = 5000;   // planner iterations per attempt (never wall time)
  unsigned attempts = 4;            // restarts with fresh seed-derived streams
  double step_s = 0.01;             // propagation and validity-check step [s]
  unsigned min_control_steps = 2;   // a sampled jerk is held 2..10 steps
  unsigned max_control_steps = 10;
  unsigned control_samples = 8;     // RRT / SST: jerks tried per extension (the closest is kept)
  double goal_bias = 0.2;           // RRT / SST
  // The region around the goal where the exact final approach is tried: tight
  // in position (OMPL plans the move), wide in velocity and acceleration (the
  // final approach fixes those within the jerk limit).
  double goal_tolerance_z_m = 0.005;
  double goal_tolerance_v_mps = 0.20;
  double goal_tolerance_a_mps2 = 2.0;
  int final_approach_max_steps = 20;  // longest final approach: 3 x 20 steps
};

class LiftPlanner {
 public:
  // Validates both; throws bws::Error naming the bad field.
  explicit LiftPlanner(const DeviceConfig& config, PlannerOptions options = {});

  LiftPlan plan(const MoveRequest& request, uint64_t seed) const;

  const DeviceConfig& config() const { return config_; }
  const PlannerOptions& options() const { return options_; }
  // The position allowance the planner keeps between its validity checks
  // (docs/planning.md, "Between checks") for this pelvis path: a start must
  // clear every zone edge by more than this.
  double check_margin_m(const PelvisPath& pelvis) const;

 private:
  DeviceConfig config_;
  PlannerOptions options_;
};

}  // namespace bws::planning
