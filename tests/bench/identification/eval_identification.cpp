// Identification accuracy on the reference plant: a position step and a sine
// sweep with a standing subject in the harness, load-cell noise as on the
// reference plant, over several seeds. Prints true vs identified with % error,
// and the controller gains from the identified model.
//
//   eval_identification [n_seeds=5] [--no-pelvis] [--noise SIGMA_N] [--mass KG] [--delay MS]
#include "identification/gains.hpp"
#include "identification/identify.hpp"
#include "hardware/sim/identification_experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace id = bws::identification;

namespace {
double pct(double est, double truth) { return 100.0 * (est - truth) / truth; }
}  // namespace

int main(int argc, char** argv) {
  int n_seeds = 5;
  bool with_pelvis = true;
  double noise_n = -1.0, mass_kg = -1.0, delay_ms = -1.0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--no-pelvis") == 0) {
      with_pelvis = false;
    } else if (std::strcmp(argv[i], "--noise") == 0 && i + 1 < argc) {
      noise_n = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--delay") == 0 && i + 1 < argc) {
      delay_ms = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--mass") == 0 && i + 1 < argc) {
      mass_kg = std::atof(argv[++i]);
    } else {
      n_seeds = std::atoi(argv[i]);
    }
  }
  bws::sim::Experiment e;
  e.with_pelvis = with_pelvis;
  if (noise_n >= 0.0) e.plant.load_cell.noise_sd_n = noise_n;
  if (mass_kg > 0.0) e.plant.body.mass_kg = mass_kg;
  if (delay_ms >= 0.0) e.plant.lift.transport_delay_s = delay_ms * 1e-3;
  const auto& tp = e.plant;
  std::printf("plant: k %.1f N/m, c %.1f N s/m, delay %.2f ms, servo %.2f Hz zeta %.2f, noise %.1f N, mass %.0f kg\n",
              tp.harness.stiffness_n_per_m, tp.harness.damping_n_per_mps, tp.lift.transport_delay_s * 1e3,
              tp.lift.servo_bandwidth_hz, tp.lift.servo_damping, tp.load_cell.noise_sd_n, tp.body.mass_kg);
  std::printf("pelvis height %s\n", with_pelvis ? "measured" : "assumed constant");
  std::printf("%4s %10s %7s %10s %7s %9s %7s %9s %7s %8s %7s %6s\n", "seed", "k", "err%", "c", "err%", "delay_ms",
              "err%", "bw_hz", "err%", "zeta", "err%", "s");
  double worst_k = 0, worst_c = 0, worst_d = 0;
  for (int seed = 1; seed <= n_seeds; ++seed) {
    e.plant.seed = static_cast<uint64_t>(seed);
    const std::vector<id::ResponseRecord> records{bws::sim::run_step(e), bws::sim::run_sweep(e)};
    const auto t0 = std::chrono::steady_clock::now();
    const id::IdentifiedPlant m = id::identify(records);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double ek = pct(m.harness.stiffness_n_per_m, tp.harness.stiffness_n_per_m);
    const double ec = pct(m.harness.damping_n_per_mps, tp.harness.damping_n_per_mps);
    const double ed = pct(m.lift.delay_s, tp.lift.transport_delay_s);
    std::printf("%4d %10.1f %7.2f %10.1f %7.2f %9.3f %7.2f %9.2f %7.2f %8.3f %7.2f %6.2f\n", seed,
                m.harness.stiffness_n_per_m, ek, m.harness.damping_n_per_mps, ec, m.lift.delay_s * 1e3, ed,
                m.lift.bandwidth_hz, pct(m.lift.bandwidth_hz, tp.lift.servo_bandwidth_hz), m.lift.damping,
                pct(m.lift.damping, tp.lift.servo_damping), secs);
    std::printf("     lift: rho %.3f (true %.3f)  1/m %.4f (true %.4f)  beta %.2f (true %.2f)  gamma %.3f (true %.3f)"
                "  rms %.2f um, harness rms %.2f N\n",
                m.lift.integral_ratio, tp.lift.integral_ratio, m.lift.load_per_kg, 1.0 / tp.lift.reflected_mass_kg,
                m.lift.viscous_per_s, tp.lift.viscous_n_per_mps / tp.lift.reflected_mass_kg, m.lift.coulomb_mps2,
                tp.lift.coulomb_n / tp.lift.reflected_mass_kg, m.lift_rms_residual_m * 1e6, m.harness_rms_residual_n);
    worst_k = std::max(worst_k, std::fabs(ek));
    worst_c = std::max(worst_c, std::fabs(ec));
    worst_d = std::max(worst_d, std::fabs(ed));
    if (seed == 1) {
      const id::ControllerGains g = id::design_gains(m);
      std::printf("     gains (target 3 Hz, zeta 0.6): K_F %.3g m/s/N, crossover %.2f Hz, PM %.1f deg, preview %.2f ms\n",
                  g.force_gain_mps_per_n, g.force_bandwidth_hz, g.phase_margin_deg, g.position_preview_s * 1e3);
    }
  }
  std::printf("worst |error| over %d seeds: k %.2f %%, c %.2f %%, delay %.2f %%\n", n_seeds, worst_k, worst_c, worst_d);
  return 0;
}
