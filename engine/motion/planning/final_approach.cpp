#include "motion/planning/final_approach.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace bws::planning {
namespace {

// One constant-jerk step of duration T on x = (z, v, a): x' = Phi x + B j.
Eigen::Matrix3d transition(double T) {
  Eigen::Matrix3d phi;
  phi << 1.0, T, T * T / 2.0, 0.0, 1.0, T, 0.0, 0.0, 1.0;
  return phi;
}

Eigen::Vector3d input(double T) { return {T * T * T / 6.0, T * T / 2.0, T}; }

}  // namespace

std::optional<std::array<JerkSegment, 3>> final_approach(
    const LiftState& from, const LiftState& goal, const FinalApproachSettings& settings,
    const std::function<bool(const LiftState&)>& valid) {
  const Eigen::Vector3d x0(from.z_m, from.v_mps, from.a_mps2);
  const Eigen::Vector3d xg(goal.z_m, goal.v_mps, goal.a_mps2);
  for (int k = 1; k <= settings.max_steps; ++k) {
    const double T = k * settings.step_s;
    const Eigen::Matrix3d phi = transition(T);
    const Eigen::Vector3d b = input(T);
    Eigen::Matrix3d m;
    m.col(0) = phi * phi * b;
    m.col(1) = phi * b;
    m.col(2) = b;
    // The triple integrator is controllable, so m is invertible for T > 0.
    const Eigen::Vector3d jerks = m.fullPivLu().solve(xg - phi * phi * phi * x0);
    if (!jerks.allFinite() || jerks.cwiseAbs().maxCoeff() > settings.j_max_mps3) continue;

    std::array<JerkSegment, 3> segs;
    LiftState s = from;
    bool ok = true;
    for (int i = 0; i < 3 && ok; ++i) {
      segs[i] = JerkSegment{s.t_s, s.z_m, s.v_mps, s.a_mps2, jerks[i], T};
      for (int step = 1; step <= k && ok; ++step) ok = valid(segs[i].at(s.t_s + step * settings.step_s));
      s = segs[i].end();
    }
    if (ok) return segs;
  }
  return std::nullopt;
}

}  // namespace bws::planning
