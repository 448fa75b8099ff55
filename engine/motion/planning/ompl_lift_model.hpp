#pragma once
// The lift move as an OMPL control problem (internal to LiftPlanner).
// State (t, z, ż, z̈) in R^4; control: jerk in [-j_max, j_max]; propagation:
// the exact triple integrator. Validity: the LiftZones region shrunk by the
// margins that cover what can happen between two checks one step apart.
// The goal is the set of states near the goal from which final_approach
// reaches it exactly. Every random number comes from a SeedSequence made from
// the plan's seed, so a plan depends only on its inputs and seed.

#include "core/rng.hpp"
#include "motion/planning/final_approach.hpp"
#include "motion/planning/lift_zones.hpp"

#include <ompl/base/ProjectionEvaluator.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/control/ControlSampler.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/StatePropagator.h>

#include <memory>

namespace bws::planning::ompl_model {

namespace ob = ompl::base;
namespace oc = ompl::control;

enum Axis { kT = 0, kZ = 1, kV = 2, kA = 3 };

// Hands out the seeds of one plan's random streams in allocation order
// (OMPL allocates its samplers in a fixed order, so the streams are fixed too).
class SeedSequence {
 public:
  explicit SeedSequence(uint64_t seed) : root_(seed) {}
  uint64_t next() { return root_.fork(count_++).next_u64(); }

 private:
  Rng root_;
  uint64_t count_ = 0;
};
using SeedSequencePtr = std::shared_ptr<SeedSequence>;

LiftState to_lift_state(const ob::State* s);
void from_lift_state(const LiftState& in, ob::State* s);

// The region a plan lives in: zones, time window and check margins.
struct ProblemRegion {
  const LiftZones* zones = nullptr;
  double t0_s = 0.0, t1_s = 0.0;
  double margin_z_m = 0.0, margin_v_mps = 0.0;
  bool valid(const LiftState& s) const {
    return s.t_s >= t0_s && s.t_s <= t1_s && zones->contains(s, margin_z_m, margin_v_mps);
  }
};

// R^4 with a distance that weighs each axis by its range (metres, m/s, m/s^2
// and seconds are not comparable), the (z, ż) projection KPIECE1 grids, and
// seeded samplers that draw z inside the zone at the drawn time.
class LiftStateSpace : public ob::RealVectorStateSpace {
 public:
  LiftStateSpace(const ProblemRegion& region, SeedSequencePtr seeds);
  double distance(const ob::State* a, const ob::State* b) const override;
  void registerProjections() override;
  ob::StateSamplerPtr allocDefaultStateSampler() const override;
  const ProblemRegion& region() const { return region_; }

 private:
  ProblemRegion region_;
  SeedSequencePtr seeds_;
  double inv_range_[4];
};

class JerkPropagator : public oc::StatePropagator {
 public:
  using oc::StatePropagator::StatePropagator;
  void propagate(const ob::State* state, const oc::Control* control, double duration,
                 ob::State* result) const override;
};

class ZoneValidityChecker : public ob::StateValidityChecker {
 public:
  ZoneValidityChecker(const ob::SpaceInformationPtr& si, const ProblemRegion& region)
      : ob::StateValidityChecker(si), region_(region) {}
  bool isValid(const ob::State* state) const override { return region_.valid(to_lift_state(state)); }

 private:
  ProblemRegion region_;
};

// Uniform jerk in [-j_max, j_max] and uniform step counts, from bws::Rng.
class JerkSampler : public oc::ControlSampler {
 public:
  JerkSampler(const oc::ControlSpace* space, double j_max, uint64_t seed);
  void sample(oc::Control* control) override;
  unsigned int sampleStepCount(unsigned int min_steps, unsigned int max_steps) override;

 private:
  double j_max_;
  Rng rng_bws_;
};

// Tolerances of the region around the goal from which the final approach is
// tried (from PlannerOptions).
struct GoalTolerance {
  double z_m, v_mps, a_mps2;
};

class ApproachableGoal : public ob::GoalSampleableRegion {
 public:
  ApproachableGoal(const oc::SpaceInformationPtr& si, const LiftState& goal, const GoalTolerance& tol,
                   const ProblemRegion& region, const FinalApproachSettings& approach, uint64_t seed);
  // Max over axes of |error| / tolerance: <= 1 inside the region.
  double distanceGoal(const ob::State* st) const override;
  using ob::GoalSampleableRegion::isSatisfied;
  bool isSatisfied(const ob::State* st, double* distance) const override;
  void sampleGoal(ob::State* st) const override;
  unsigned int maxSampleCount() const override;
  std::optional<std::array<JerkSegment, 3>> approach_from(const LiftState& s) const;
  // True once isSatisfied accepted a state: the termination condition "first
  // exact solution" for every planner (SST adds its solution to the problem
  // definition only when it stops, so OMPL's exactSolnPlannerTerminationCondition
  // would let it run to the budget).
  bool reached() const { return reached_; }

 private:
  LiftState goal_;
  GoalTolerance tol_;
  ProblemRegion region_;
  FinalApproachSettings approach_;
  mutable Rng rng_;
  mutable bool reached_ = false;
};

}  // namespace bws::planning::ompl_model
