// Jerk-limited braking kinematics against hand-computed profiles and a
// fine-step numerical reference.
#include "motion/braking.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace bws::motion {
namespace {

constexpr double kA = 3.0;
constexpr double kJ = 60.0;

TEST(Braking, IntegrateIsExactForConstantJerk) {
  const MotionState s{1.0, 0.2, -0.5};
  const MotionState r = integrate(s, 4.0, 0.5);
  EXPECT_DOUBLE_EQ(r.a, -0.5 + 2.0);
  EXPECT_DOUBLE_EQ(r.v, 0.2 - 0.25 + 0.5);
  EXPECT_DOUBLE_EQ(r.z, 1.0 + 0.1 - 0.0625 + 4.0 * 0.125 / 6.0);
}

TEST(Braking, TrapezoidalStopFromCruiseMatchesHandComputation) {
  // v0 = 0.5, a0 = 0: ramp to -A in A/J = 0.05 s, hold (0.5 - A^2/J)/A = 0.11667 s,
  // ramp back in 0.05 s; the S-curve is point-symmetric, so the distance is v0*T/2.
  const RestProfile p(MotionState{1.0, 0.5, 0.0}, kA, kJ);
  const double T = 0.05 + (0.5 - 9.0 / 60.0) / 3.0 + 0.05;
  EXPECT_NEAR(p.duration(), T, 1e-12);
  EXPECT_NEAR(p.end().z, 1.0 + 0.5 * T / 2.0, 1e-12);
  EXPECT_EQ(p.end().v, 0.0);
  EXPECT_NEAR(max_position_when_stopping(MotionState{1.0, 0.5, 0.0}, kA, kJ), 1.0 + 0.5 * T / 2.0, 1e-12);
}

TEST(Braking, TriangularStopFromSmallSpeed) {
  // v0 = 0.06 < A^2/J = 0.15: peak deceleration sqrt(J v0) = 1.897, no hold, T = 2 sqrt(v0/J).
  const RestProfile p(MotionState{0.0, 0.06, 0.0}, kA, kJ);
  EXPECT_NEAR(p.duration(), 2.0 * std::sqrt(0.06 / kJ), 1e-12);
  EXPECT_NEAR(p.sample(p.duration() / 2).a, -std::sqrt(kJ * 0.06), 1e-9);
  EXPECT_NEAR(p.end().z, 0.06 * p.duration() / 2.0, 1e-12);
}

TEST(Braking, ProfileHonoursBoundsAndEndsAtRestFromManyStates) {
  for (double v = -0.5; v <= 0.5; v += 0.05) {
    for (double a = -kA; a <= kA; a += 0.25) {
      const MotionState s{0.0, v, a};
      const RestProfile p(s, kA, kJ);
      // Fine-step reference: sample the profile and check the bounds and the extremes.
      double zmax = s.z, zmin = s.z;
      const int n = 4000;
      MotionState prev = s;
      for (int i = 1; i <= n; ++i) {
        const MotionState q = p.sample(p.duration() * i / n);
        EXPECT_LE(std::fabs(q.a), kA + 1e-9);
        EXPECT_LE(std::fabs(q.a - prev.a) / (p.duration() / n), kJ * (1 + 1e-6) + 1e-6);
        EXPECT_LE(q.v, std::max(velocity_extent_up(s, kJ), 0.0) + 1e-9);
        EXPECT_GE(q.v, std::min(velocity_extent_down(s, kJ), 0.0) - 1e-9);
        zmax = std::max(zmax, q.z);
        zmin = std::min(zmin, q.z);
        prev = q;
      }
      const MotionState e = p.sample(p.duration());
      EXPECT_NEAR(e.v, 0.0, 1e-9) << "v=" << v << " a=" << a;
      EXPECT_NEAR(e.a, 0.0, 1e-9) << "v=" << v << " a=" << a;
      // The extremes while stopping; when the motion reverses, the top is reached before the end.
      EXPECT_NEAR(max_position_when_stopping(s, kA, kJ), zmax, 1e-6) << "v=" << v << " a=" << a;
      EXPECT_NEAR(min_position_when_stopping(s, kA, kJ), zmin, 1e-6) << "v=" << v << " a=" << a;
    }
  }
}

TEST(Braking, StoppingExtentIsMonotoneInTheState) {
  // The envelope bisects on it, so it must not decrease with z, v or a.
  double last = -1e9;
  for (double a = -kA; a <= kA; a += 0.01) {
    const double m = max_position_when_stopping(MotionState{0.0, 0.1, a}, kA, kJ);
    EXPECT_GE(m, last - 1e-12) << "a=" << a;
    last = m;
  }
  last = -1e9;
  for (double v = -0.5; v <= 0.5; v += 0.001) {
    const double m = max_position_when_stopping(MotionState{0.0, v, -1.0}, kA, kJ);
    EXPECT_GE(m, last - 1e-12) << "v=" << v;
    last = m;
  }
}

}  // namespace
}  // namespace bws::motion
