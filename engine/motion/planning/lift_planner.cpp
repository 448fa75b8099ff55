#include "motion/planning/lift_planner.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"
#include "motion/planning/escape_path.hpp"
#include "motion/planning/ompl_lift_model.hpp"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SimpleDirectedControlSampler.h>
#include <ompl/control/planners/kpiece/KPIECE1.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/planners/sst/SST.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace bws::planning {
namespace {

namespace ob = ompl::base;
namespace oc = ompl::control;
using namespace ompl_model;

// An OMPL planner whose own random stream (the protected rng_) is seeded from
// the plan's seed instead of OMPL's process-wide seed generator, so that each
// plan is reproducible in any order within one process.
template <class Planner>
class Seeded : public Planner {
 public:
  Seeded(const oc::SpaceInformationPtr& si, uint64_t seed) : Planner(si) {
    this->rng_.setLocalSeed(static_cast<std::uint_fast32_t>(seed & 0xffffffffu));
  }
};

// OMPL 1.5.2's control::SST deletes its witnesses without freeing their state
// and control (LeakSanitizer shows them allocated in findClosestWitness); free
// them before SST's own destructor deletes the witness objects.
class SeededSST : public Seeded<oc::SST> {
 public:
  using Seeded<oc::SST>::Seeded;
  ~SeededSST() override {
    if (!witnesses_) return;
    std::vector<Motion*> witnesses;
    witnesses_->list(witnesses);
    for (Motion* w : witnesses) {
      if (w->state_) si_->freeState(w->state_);
      if (w->control_) siC_->freeControl(w->control_);
      w->state_ = nullptr;
      w->control_ = nullptr;
    }
  }
};

// Nearest neighbours by linear scan: OMPL's default (GNAT) picks pivots with an
// RNG of its own that cannot be seeded from outside.
ob::PlannerPtr make_planner(PlannerKind kind, const oc::SpaceInformationPtr& si,
                            const ob::ProblemDefinitionPtr& pdef, const PlannerOptions& o, uint64_t seed) {
  switch (kind) {
    case PlannerKind::RRT: {
      auto p = std::make_shared<Seeded<oc::RRT>>(si, seed);
      p->setProblemDefinition(pdef);
      p->setGoalBias(o.goal_bias);
      p->setNearestNeighbors<ompl::NearestNeighborsLinear>();
      return p;
    }
    case PlannerKind::SST: {
      auto p = std::make_shared<SeededSST>(si, seed);
      p->setProblemDefinition(pdef);
      p->setGoalBias(o.goal_bias);
      p->setSelectionRadius(0.05);  // in the space's range-normalised distance
      p->setPruningRadius(0.02);
      // SST's pruning compares costs; state-space path length is what it defaults
      // to anyway (set here so that it does not warn on every plan).
      pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
      p->setNearestNeighbors<ompl::NearestNeighborsLinear>();
      return p;
    }
    case PlannerKind::KPIECE1: {
      auto p = std::make_shared<Seeded<oc::KPIECE1>>(si, seed);
      p->setProblemDefinition(pdef);
      p->setup();
      return p;
    }
  }
  throw Error("planning: unknown planner kind");
}

bool finite(const LiftState& s) {
  return std::isfinite(s.t_s) && std::isfinite(s.z_m) && std::isfinite(s.v_mps) && std::isfinite(s.a_mps2);
}

std::string state_text(const LiftState& s) {
  return "(z " + format_number(s.z_m) + " m, v " + format_number(s.v_mps) + " m/s, a " +
         format_number(s.a_mps2) + " m/s^2)";
}

// What a path can do between two validity checks one step h apart. Position is
// C2 with |z̈| <= a_max, so it leaves the chord of two checked points by at most
// a_max h^2/8; velocity has |jerk| <= j_max, so it overshoots by j_max h^2/8. The
// pelvis curve is piecewise linear: each kink inside a step can lift it above
// its chord by (slope change) h/4.
double position_margin(const LiftZones& zones, double h) {
  double m = zones.a_max() * h * h / 8.0;
  const PelvisPath& p = zones.pelvis();
  if (!p.empty() && p.samples().size() > 2) {
    const double kinks_per_step = std::floor(h / p.min_spacing_s()) + 1.0;
    m += p.max_slope_change_mps() * kinks_per_step * h / 4.0;
  }
  return m;
}

// A start that no path within the limits can keep inside the (shrunk) zone:
// even the highest path from it falls below the lower edge, or the lowest
// rises above the upper edge, within kEscapeWindowS (escape_path.hpp). The
// search could only spend its whole budget on it; this says why instead.
std::string doomed_start(const LiftState& start, const LiftZones& zones, const ProblemRegion& region) {
  const LiftLimits limits{zones.v_max(), zones.a_max(), zones.j_max()};
  const double window = std::min(kEscapeWindowS, region.t1_s - region.t0_s);
  const double m = region.margin_z_m;
  auto edge_name = [&](double t, bool lower) {
    const PelvisPath& p = zones.pelvis();
    const double edge = lower ? zones.lower_at(t) : zones.upper_at(t);
    const bool stop = lower ? edge == zones.z_min() : edge == zones.z_max();
    return std::string(stop ? (lower ? "the lowest allowed position " : "the highest allowed position ")
                            : (lower ? "the harness slack limit " : "the over-lift limit ")) +
           format_number(edge) + " m" + (stop ? "" : " (pelvis " + format_number(p.height_at(t)) + " m)") +
           " + the check margin " + format_number(m) + " m";
  };
  const Clearance up = clearance_above(start, limits, [&](double t) { return zones.lower_at(t) + m; }, window);
  if (up.min_m < 0.0)
    return "start " + state_text(start) + " cannot stay inside the zones: even at full upward jerk the lift is " +
           format_number(-up.min_m * 1e3) + " mm below " + edge_name(up.t_s, true) + " at t " + format_number(up.t_s) + " s";
  const Clearance down = clearance_below(start, limits, [&](double t) { return zones.upper_at(t) - m; }, window);
  if (down.min_m < 0.0)
    return "start " + state_text(start) + " cannot stay inside the zones: even at full downward jerk the lift is " +
           format_number(-down.min_m * 1e3) + " mm above " + edge_name(down.t_s, false) + " at t " +
           format_number(down.t_s) + " s";
  return {};
}

void check_options(const PlannerOptions& o) {
  auto bad = [](const std::string& what) { throw Error("planner options: " + what); };
  if (o.max_iterations == 0) bad("max_iterations must be > 0");
  if (o.attempts == 0) bad("attempts must be > 0");
  if (!(std::isfinite(o.step_s) && o.step_s > 0.0)) bad("step_s (" + format_number(o.step_s) + ") must be > 0");
  if (o.min_control_steps == 0 || o.min_control_steps > o.max_control_steps)
    bad("control steps must satisfy 1 <= min_control_steps (" + std::to_string(o.min_control_steps) +
        ") <= max_control_steps (" + std::to_string(o.max_control_steps) + ")");
  if (o.control_samples == 0) bad("control_samples must be > 0");
  if (!(o.goal_bias >= 0.0 && o.goal_bias <= 1.0)) bad("goal_bias (" + format_number(o.goal_bias) + ") must be in [0, 1]");
  if (!(o.goal_tolerance_z_m > 0.0 && o.goal_tolerance_v_mps > 0.0 && o.goal_tolerance_a_mps2 > 0.0))
    bad("goal tolerances must be > 0");
  if (o.final_approach_max_steps < 1) bad("final_approach_max_steps must be >= 1");
}

// One planning attempt: the OMPL problem for `region`, solved within the
// iteration budget. Every random stream is drawn from attempt_seed.
std::optional<LiftPlan> solve_once(const MoveRequest& r, const ProblemRegion& region, const LiftState& goal,
                                   const PlannerOptions& o, uint64_t attempt_seed, unsigned& iterations_used) {
  const LiftZones& zones = *region.zones;
  auto seeds = std::make_shared<SeedSequence>(attempt_seed);
  auto space = std::make_shared<LiftStateSpace>(region, seeds);
  auto cspace = std::make_shared<oc::RealVectorControlSpace>(space, 1);
  ob::RealVectorBounds jerk_bounds(1);
  jerk_bounds.setLow(-zones.j_max());
  jerk_bounds.setHigh(zones.j_max());
  cspace->setBounds(jerk_bounds);
  const double j_max = zones.j_max();
  cspace->setControlSamplerAllocator([seeds, j_max](const oc::ControlSpace* cs) -> oc::ControlSamplerPtr {
    return std::make_shared<JerkSampler>(cs, j_max, seeds->next());
  });
  auto si = std::make_shared<oc::SpaceInformation>(space, cspace);
  si->setStatePropagator(std::make_shared<JerkPropagator>(si));
  si->setStateValidityChecker(std::make_shared<ZoneValidityChecker>(si, region));
  si->setPropagationStepSize(o.step_s);
  si->setMinMaxControlDuration(o.min_control_steps, o.max_control_steps);
  const unsigned k = o.control_samples;
  si->setDirectedControlSamplerAllocator([k](const oc::SpaceInformation* s) -> oc::DirectedControlSamplerPtr {
    return std::make_shared<oc::SimpleDirectedControlSampler>(s, k);
  });
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(space);
  from_lift_state(r.start, start.get());
  pdef->addStartState(start);
  const GoalTolerance tol{o.goal_tolerance_z_m, o.goal_tolerance_v_mps, o.goal_tolerance_a_mps2};
  const FinalApproachSettings approach{j_max, o.step_s, o.final_approach_max_steps};
  auto goal_region = std::make_shared<ApproachableGoal>(si, goal, tol, region, approach, seeds->next());
  pdef->setGoal(goal_region);

  const ob::PlannerPtr planner = make_planner(o.planner, si, pdef, o, seeds->next());
  ob::IterationTerminationCondition iterations(o.max_iterations);
  const ob::PlannerTerminationCondition ptc = ob::plannerOrTerminationCondition(
      iterations, ob::PlannerTerminationCondition([goal_region] { return goal_region->reached(); }));
  const ob::PlannerStatus status = planner->solve(ptc);
  // The condition is evaluated once per planner iteration (once more when the
  // budget runs out).
  iterations_used = std::min(iterations.getTimesCalled(), o.max_iterations);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return std::nullopt;

  // --- the solution: OMPL's constant-jerk controls, then the exact final approach.
  auto& path = *pdef->getSolutionPath()->as<oc::PathControl>();
  LiftPlan plan;
  for (size_t i = 0; i < path.getControlCount(); ++i) {
    const LiftState s = to_lift_state(path.getState(i));
    const double jerk = path.getControl(i)->as<oc::RealVectorControlSpace::ControlType>()->values[0];
    plan.segments.push_back(JerkSegment{s.t_s, s.z_m, s.v_mps, s.a_mps2, jerk, path.getControlDuration(i)});
  }
  plan.planned_segments = plan.segments.size();
  const LiftState last = to_lift_state(path.getState(path.getStateCount() - 1));
  const auto final_segments = goal_region->approach_from(last);
  BWS_DEMAND(final_segments.has_value());  // the goal accepted `last` because this exists
  for (const auto& s : *final_segments) plan.segments.push_back(s);
  return plan;
}

// Always-on check of a finished plan against the exact (unshrunk) zones every
// millisecond and the jerk limit of every segment. The margins make a failure
// impossible by construction; a failure here is a bug, never a refusal.
std::string certify(const LiftPlan& plan, const LiftZones& zones) {
  for (const auto& s : plan.segments)
    if (!(std::abs(s.jerk_mps3) <= zones.j_max()) || !(s.duration_s > 0.0))
      return "segment at t " + format_number(s.t0_s) + " s has jerk " + format_number(s.jerk_mps3) +
             " m/s^3 over " + format_number(s.duration_s) + " s";
  const double dt = 1e-3;
  const auto n = static_cast<long>(std::ceil(plan.duration_s() / dt));
  for (long k = 0; k <= n; ++k) {
    const LiftState s = plan.at(std::min(plan.start_s() + k * dt, plan.end_s()));
    if (!zones.contains(s)) return zones.violation("plan", s);
  }
  return {};
}

}  // namespace

const char* planner_kind_name(PlannerKind kind) {
  switch (kind) {
    case PlannerKind::RRT: return "RRT";
    case PlannerKind::KPIECE1: return "KPIECE1";
    case PlannerKind::SST: return "SST";
  }
  return "unknown";
}

LiftPlanner::LiftPlanner(const DeviceConfig& config, PlannerOptions options)
    : config_(config), options_(options) {
  validate(config_);
  check_options(options_);
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);  // OMPL's per-solve info lines are noise here
}

double LiftPlanner::check_margin_m(const PelvisPath& pelvis) const {
  return position_margin(LiftZones(config_, pelvis, std::nullopt), options_.step_s);
}

LiftPlan LiftPlanner::plan(const MoveRequest& r, uint64_t seed) const {
  const std::string who = std::string("planning (") + move_kind_name(r.kind) + "): ";
  const PlannerOptions& o = options_;
  if (!finite(r.start)) throw Error(who + "start state is not finite: t " + format_number(r.start.t_s) + " s " + state_text(r.start));
  LiftState goal = r.goal;
  goal.t_s = r.start.t_s;
  if (!finite(goal)) throw Error(who + "goal state is not finite: " + state_text(r.goal));
  if (!(std::isfinite(r.max_duration_s) && r.max_duration_s > 0.0))
    throw Error(who + "max_duration_s (" + format_number(r.max_duration_s) + ") must be finite and > 0");
  if (r.max_stretch_m && !std::isfinite(*r.max_stretch_m))
    throw Error(who + "max_stretch_m (" + format_number(*r.max_stretch_m) + ") is not finite");

  const double t0 = r.start.t_s;
  double t1 = t0 + r.max_duration_s;
  if (!r.pelvis.empty()) {
    if (r.pelvis.start_s() > t0)
      throw Error(who + "the pelvis path starts at " + format_number(r.pelvis.start_s()) +
                  " s, after the move's start " + format_number(t0) + " s");
    t1 = std::min(t1, r.pelvis.end_s());
    if (t1 < t0 + 3.0 * o.step_s)
      throw Error(who + "the pelvis path ends at " + format_number(r.pelvis.end_s()) +
                  " s, too soon after the move's start " + format_number(t0) + " s");
  }

  const LiftZones zones(config_, r.pelvis, r.max_stretch_m);
  const ProblemRegion region{&zones, t0, t1, position_margin(zones, o.step_s),
                             zones.j_max() * o.step_s * o.step_s / 8.0};
  if (const std::string why = zones.violation("start", r.start); !why.empty()) throw Error(who + why);
  if (!region.valid(r.start))
    throw Error(who + "start " + state_text(r.start) + " is within the planner's check margin (" +
                format_number(region.margin_z_m) + " m, " + format_number(region.margin_v_mps) +
                " m/s) of a limit");
  if (const std::string why = doomed_start(r.start, zones, region); !why.empty()) throw Error(who + why);
  if (const std::string why = zones.unreachable("goal", goal.z_m, t0, t1); !why.empty()) throw Error(who + why);
  if (!(std::abs(goal.v_mps) <= zones.v_max() - region.margin_v_mps))
    throw Error(who + "goal velocity " + format_number(goal.v_mps) + " m/s exceeds lift.speed_max_mps " +
                format_number(zones.v_max()) + " (less the check margin " + format_number(region.margin_v_mps) + ")");
  if (!(std::abs(goal.a_mps2) <= zones.a_max()))
    throw Error(who + "goal acceleration " + format_number(goal.a_mps2) + " m/s^2 exceeds lift.accel_max_mps2 " +
                format_number(zones.a_max()));

  // Randomised planners have heavy-tailed run times: a few restarts with fresh
  // streams (still derived from the seed) end the rare long searches.
  unsigned total_iterations = 0;
  for (unsigned k = 0; k < o.attempts; ++k) {
    const uint64_t attempt_seed = k == 0 ? seed : Rng(seed).fork(0x7265747279ull + k).next_u64();
    unsigned used = 0;
    std::optional<LiftPlan> plan = solve_once(r, region, goal, o, attempt_seed, used);
    total_iterations += used;
    if (plan) {
      if (const std::string why = certify(*plan, zones); !why.empty())
        throw Error(who + "internal error, the plan failed its final check: " + why);
      plan->kind = r.kind;
      plan->seed = seed;
      plan->iterations = total_iterations;
      plan->attempts = k + 1;
      return std::move(*plan);
    }
  }
  throw Error(who + "no solution within the iteration budget of " + std::to_string(o.attempts) + " x " +
              std::to_string(o.max_iterations) + " iterations (planner " + planner_kind_name(o.planner) +
              ", seed " + std::to_string(seed) + ", from " + state_text(r.start) + " to " + state_text(r.goal) + ")");
}

}  // namespace bws::planning
