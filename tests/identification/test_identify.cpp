// Identification on the reference plant: k, c and the transport delay within
// 5 % under the load cell's noise (the target of docs/identification.md).
#include "identification/identify.hpp"
#include "identification/lift_model.hpp"
#include "hardware/sim/identification_experiment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace bws::identification {
namespace {

double rel(double est, double truth) { return std::fabs(est - truth) / truth; }

TEST(Identify, RecoversTheReferencePlantWithinFivePercent) {
  sim::Experiment e;
  e.plant.seed = 1;
  const std::vector<ResponseRecord> records{sim::run_step(e), sim::run_sweep(e)};
  const IdentifiedPlant m = identify(records);
  const sim::PlantParameters& t = e.plant;
  EXPECT_LT(rel(m.harness.stiffness_n_per_m, t.harness.stiffness_n_per_m), 0.05) << m.harness.stiffness_n_per_m;
  EXPECT_LT(rel(m.harness.damping_n_per_mps, t.harness.damping_n_per_mps), 0.05) << m.harness.damping_n_per_mps;
  EXPECT_LT(rel(m.lift.delay_s, t.lift.transport_delay_s), 0.05) << m.lift.delay_s;
  EXPECT_LT(rel(m.lift.bandwidth_hz, t.lift.servo_bandwidth_hz), 0.05) << m.lift.bandwidth_hz;
  EXPECT_LT(rel(m.lift.damping, t.lift.servo_damping), 0.05) << m.lift.damping;
  EXPECT_LT(rel(m.lift.load_per_kg, 1.0 / t.lift.reflected_mass_kg), 0.10) << m.lift.load_per_kg;
  // Residuals at the noise floors: the load cell's sigma, the encoder's micrometre.
  EXPECT_NEAR(m.harness_rms_residual_n, t.load_cell.noise_sd_n, 0.2 * t.load_cell.noise_sd_n);
  EXPECT_LT(m.lift_rms_residual_m, 3e-6);
  EXPECT_TRUE(m.harness_converged);
}

TEST(Identify, HuberLossKeepsTheHarnessFitThroughForceSpikes) {
  sim::Experiment e;
  ResponseRecord r = sim::run_sweep(e);
  for (size_t i = 300; i < r.t_s.size(); i += 97) r.measured_force_n[i] += 150.0;  // 1 % glitches
  IdentificationOptions plain, robust;
  robust.huber_n = 3.0;
  const HarnessModel a = identify_harness({r}, plain);
  const HarnessModel b = identify_harness({r}, robust);
  const double k = e.plant.harness.stiffness_n_per_m, c = e.plant.harness.damping_n_per_mps;
  EXPECT_LT(rel(b.stiffness_n_per_m, k), 0.02);
  EXPECT_LT(rel(b.damping_n_per_mps, c), 0.05);
  // The squared loss lets the spikes through into the offset and the gains.
  EXPECT_GT(std::fabs(a.force_offset_n - b.force_offset_n), 1.0);
}

TEST(LiftModel, SimulationWithTheTrueParametersReproducesTheEncoder) {
  sim::Experiment e;
  e.plant.load_cell.noise_sd_n = 0.0;
  const ResponseRecord r = sim::run_step(e);
  const sim::LiftParameters& l = e.plant.lift;
  const double p[kNumLiftParams] = {l.transport_delay_s,
                                    l.servo_bandwidth_hz,
                                    l.servo_damping,
                                    l.integral_ratio,
                                    1.0 / l.reflected_mass_kg,
                                    l.viscous_n_per_mps / l.reflected_mass_kg,
                                    l.coulomb_n / l.reflected_mass_kg};
  std::vector<double> y(r.t_s.size());
  double rest = 0.0;
  for (size_t i = 0; i < 50; ++i) rest += r.measured_force_n[i] / 50.0;
  simulate_lift(r, p, 10, rest, y.data());
  double worst = 0.0;
  for (size_t i = 0; i < y.size(); ++i) worst = std::max(worst, std::fabs(y[i] - r.measured_position_m[i]));
  EXPECT_LT(worst, 3e-6);  // encoder quantum 1 um, force quantum 0.05 N
  // A delay 1 ms off is visible far above that.
  double p_off[kNumLiftParams];
  std::copy(p, p + kNumLiftParams, p_off);
  p_off[kDelay] += 1e-3;
  simulate_lift(r, p_off, 10, rest, y.data());
  double worst_off = 0.0;
  for (size_t i = 0; i < y.size(); ++i) worst_off = std::max(worst_off, std::fabs(y[i] - r.measured_position_m[i]));
  EXPECT_GT(worst_off, 10.0 * worst);
}

}  // namespace
}  // namespace bws::identification
