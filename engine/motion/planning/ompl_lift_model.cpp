#include "motion/planning/ompl_lift_model.hpp"

#include <ompl/control/spaces/RealVectorControlSpace.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace bws::planning::ompl_model {
namespace {

using RealState = ob::RealVectorStateSpace::StateType;

// Narrows a 64-bit stream seed to OMPL's RNG seed type portably.
std::uint_fast32_t ompl_seed(uint64_t seed) { return static_cast<std::uint_fast32_t>(seed & 0xffffffffu); }

// Draws (t, z, ż, z̈) uniformly, z between the zone's bounds at the drawn t,
// so that samples do not fall where no state is valid.
class ZoneStateSampler : public ob::StateSampler {
 public:
  ZoneStateSampler(const LiftStateSpace* space, uint64_t seed)
      : ob::StateSampler(space), region_(space->region()), rng_bws_(seed) {
    rng_.setLocalSeed(ompl_seed(seed));  // the base class's stream, unused but never unseeded
  }

  void sampleUniform(ob::State* state) override {
    const auto& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    double* x = state->as<RealState>()->values;
    x[kT] = rng_bws_.uniform(b.low[kT], b.high[kT]);
    const double lo = region_.zones->lower_at(x[kT]), hi = region_.zones->upper_at(x[kT]);
    x[kZ] = lo < hi ? rng_bws_.uniform(lo, hi) : rng_bws_.uniform(b.low[kZ], b.high[kZ]);
    x[kV] = rng_bws_.uniform(b.low[kV], b.high[kV]);
    x[kA] = rng_bws_.uniform(b.low[kA], b.high[kA]);
  }

  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const auto& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    double* x = state->as<RealState>()->values;
    const double* c = near->as<RealState>()->values;
    for (int i = 0; i < 4; ++i)
      x[i] = rng_bws_.uniform(std::max(b.low[i], c[i] - distance), std::min(b.high[i], c[i] + distance));
  }

  void sampleGaussian(ob::State* state, const ob::State* mean, double std_dev) override {
    double* x = state->as<RealState>()->values;
    const double* c = mean->as<RealState>()->values;
    for (int i = 0; i < 4; ++i) x[i] = rng_bws_.normal(c[i], std_dev);
    space_->enforceBounds(state);
  }

 private:
  ProblemRegion region_;
  Rng rng_bws_;
};

// KPIECE1's grid: height and velocity, 25 cells across each range.
class HeightVelocityProjection : public ob::ProjectionEvaluator {
 public:
  HeightVelocityProjection(const ob::StateSpace* space, double cell_z, double cell_v)
      : ob::ProjectionEvaluator(space), cell_z_(cell_z), cell_v_(cell_v) {}
  unsigned int getDimension() const override { return 2; }
  void defaultCellSizes() override { cellSizes_ = {cell_z_, cell_v_}; }
  void project(const ob::State* state, Eigen::Ref<Eigen::VectorXd> out) const override {
    const double* x = state->as<RealState>()->values;
    out[0] = x[kZ];
    out[1] = x[kV];
  }

 private:
  double cell_z_, cell_v_;
};

}  // namespace

LiftState to_lift_state(const ob::State* s) {
  const double* x = s->as<RealState>()->values;
  return LiftState{x[kT], x[kZ], x[kV], x[kA]};
}

void from_lift_state(const LiftState& in, ob::State* s) {
  double* x = s->as<RealState>()->values;
  x[kT] = in.t_s;
  x[kZ] = in.z_m;
  x[kV] = in.v_mps;
  x[kA] = in.a_mps2;
}

LiftStateSpace::LiftStateSpace(const ProblemRegion& region, SeedSequencePtr seeds)
    : ob::RealVectorStateSpace(4), region_(region), seeds_(std::move(seeds)) {
  const LiftZones& z = *region.zones;
  ob::RealVectorBounds b(4);
  b.setLow(kT, region.t0_s);
  b.setHigh(kT, region.t1_s);
  b.setLow(kZ, z.z_min());
  b.setHigh(kZ, z.z_max());
  b.setLow(kV, -z.v_max());
  b.setHigh(kV, z.v_max());
  b.setLow(kA, -z.a_max());
  b.setHigh(kA, z.a_max());
  setBounds(b);
  for (int i = 0; i < 4; ++i) inv_range_[i] = 1.0 / (b.high[i] - b.low[i]);
  setName("lift_t_z_v_a");
}

double LiftStateSpace::distance(const ob::State* a, const ob::State* b) const {
  const double* x = a->as<RealState>()->values;
  const double* y = b->as<RealState>()->values;
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double d = (x[i] - y[i]) * inv_range_[i];
    sum += d * d;
  }
  return std::sqrt(sum);
}

void LiftStateSpace::registerProjections() {
  const auto& b = getBounds();
  registerDefaultProjection(std::make_shared<HeightVelocityProjection>(
      this, (b.high[kZ] - b.low[kZ]) / 25.0, (b.high[kV] - b.low[kV]) / 25.0));
}

ob::StateSamplerPtr LiftStateSpace::allocDefaultStateSampler() const {
  return std::make_shared<ZoneStateSampler>(this, seeds_->next());
}

void JerkPropagator::propagate(const ob::State* state, const oc::Control* control, double duration,
                               ob::State* result) const {
  const double jerk = control->as<oc::RealVectorControlSpace::ControlType>()->values[0];
  from_lift_state(integrate_jerk(to_lift_state(state), jerk, duration), result);
}

JerkSampler::JerkSampler(const oc::ControlSpace* space, double j_max, uint64_t seed)
    : oc::ControlSampler(space), j_max_(j_max), rng_bws_(seed) {
  rng_.setLocalSeed(ompl_seed(seed));
}

void JerkSampler::sample(oc::Control* control) {
  control->as<oc::RealVectorControlSpace::ControlType>()->values[0] = rng_bws_.uniform(-j_max_, j_max_);
}

unsigned int JerkSampler::sampleStepCount(unsigned int min_steps, unsigned int max_steps) {
  const uint64_t span = uint64_t(max_steps) - min_steps + 1;
  return min_steps + static_cast<unsigned int>(rng_bws_.next_u64() % span);
}

ApproachableGoal::ApproachableGoal(const oc::SpaceInformationPtr& si, const LiftState& goal,
                                   const GoalTolerance& tol, const ProblemRegion& region,
                                   const FinalApproachSettings& approach, uint64_t seed)
    : ob::GoalSampleableRegion(si), goal_(goal), tol_(tol), region_(region), approach_(approach), rng_(seed) {
  setThreshold(1.0);
}

double ApproachableGoal::distanceGoal(const ob::State* st) const {
  const LiftState s = to_lift_state(st);
  return std::max({std::abs(s.z_m - goal_.z_m) / tol_.z_m, std::abs(s.v_mps - goal_.v_mps) / tol_.v_mps,
                   std::abs(s.a_mps2 - goal_.a_mps2) / tol_.a_mps2});
}

std::optional<std::array<JerkSegment, 3>> ApproachableGoal::approach_from(const LiftState& s) const {
  return final_approach(s, goal_, approach_, [this](const LiftState& x) { return region_.valid(x); });
}

bool ApproachableGoal::isSatisfied(const ob::State* st, double* distance) const {
  const double d = distanceGoal(st);
  if (distance) *distance = d;
  const bool ok = d <= threshold_ && approach_from(to_lift_state(st)).has_value();
  reached_ = reached_ || ok;
  return ok;
}

void ApproachableGoal::sampleGoal(ob::State* st) const {
  LiftState s = goal_;
  s.t_s = rng_.uniform(region_.t0_s, region_.t1_s);
  from_lift_state(s, st);
}

unsigned int ApproachableGoal::maxSampleCount() const { return std::numeric_limits<unsigned int>::max(); }

}  // namespace bws::planning::ompl_model
