// Gains from the identified model follow the documented rule (gains.hpp).
#include "identification/gains.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

namespace bws::identification {
namespace {

constexpr double kPi = 3.14159265358979323846;

IdentifiedPlant reference_like(double delay_s) {
  IdentifiedPlant m;
  m.harness.stiffness_n_per_m = 8000.0;
  m.harness.damping_n_per_mps = 400.0;
  m.lift = LiftModel{delay_s, 15.0, 0.8, 0.125, 0.025, 3.75, 0.75};
  return m;
}

// |L(j w)| and the phase margin of the force loop L = K k G e^{-s tau} / s.
void loop_at(const IdentifiedPlant& m, double K, double w, double& mag, double& pm_deg) {
  const std::complex<double> L = K * m.harness.stiffness_n_per_m * lift_response(m.lift, w) *
                                 std::exp(std::complex<double>(0.0, -w * m.lift.delay_s)) /
                                 std::complex<double>(0.0, w);
  mag = std::abs(L);
  pm_deg = 180.0 + std::arg(L) * 180.0 / kPi;
}

TEST(DesignGains, ReachableTargetGivesThatCrossover) {
  const IdentifiedPlant m = reference_like(0.004);
  const ControllerGains g = design_gains(m, GainTargets{3.0, 0.6, 1.0});
  EXPECT_NEAR(g.force_bandwidth_hz, 3.0, 1e-9);
  double mag = 0, pm = 0;
  loop_at(m, g.force_gain_mps_per_n, 2.0 * kPi * 3.0, mag, pm);
  EXPECT_NEAR(mag, 1.0, 1e-9);
  EXPECT_NEAR(pm, g.phase_margin_deg, 1e-6);
  EXPECT_GE(g.phase_margin_deg, 60.0);
}

TEST(DesignGains, DelayLowersTheCrossoverToKeepThePhaseMargin) {
  const IdentifiedPlant m = reference_like(0.040);  // a slow link: 40 ms
  const ControllerGains g = design_gains(m, GainTargets{5.0, 0.6, 1.0});
  EXPECT_LT(g.force_bandwidth_hz, 5.0);
  EXPECT_NEAR(g.phase_margin_deg, 60.0, 0.01);
  double mag = 0, pm = 0;
  loop_at(m, g.force_gain_mps_per_n, 2.0 * kPi * g.force_bandwidth_hz, mag, pm);
  EXPECT_NEAR(mag, 1.0, 1e-9);
}

TEST(DesignGains, PreviewIsTheDelayPlusTheLiftLag) {
  // A near-ideal servo: the preview is the transport delay.
  IdentifiedPlant fast = reference_like(0.004);
  fast.lift.bandwidth_hz = 100.0;
  fast.lift.viscous_per_s = 0.0;
  EXPECT_NEAR(design_gains(fast).position_preview_s, 0.004, 2e-4);
  // Viscous friction not fed forward makes the lift lag: more preview.
  IdentifiedPlant slow = reference_like(0.004);
  slow.lift.viscous_per_s = 50.0;
  EXPECT_GT(design_gains(slow).position_preview_s, design_gains(reference_like(0.004)).position_preview_s);
  EXPECT_EQ(design_gains(slow).velocity_ff_gain, 1.0);
}

}  // namespace
}  // namespace bws::identification
