#include "identification/gains.hpp"

#include "core/error.hpp"

#include <cmath>
#include <sstream>

namespace bws::identification {
namespace {

constexpr double kPi = 3.14159265358979323846;

void require_positive(const char* key, double v) { require_positive_finite(v, "design_gains", key); }

// Phase margin of L = K k G e^{-s tau}/s at w [deg]; the gain cancels in the phase.
double phase_margin_deg(const LiftModel& lift, double w) {
  const double phase = std::arg(lift_response(lift, w)) - w * lift.delay_s - kPi / 2.0;
  return 180.0 + phase * 180.0 / kPi;
}

}  // namespace

std::complex<double> lift_response(const LiftModel& m, double w) {
  // Linearised lift model (lift_model.hpp without the load and Coulomb terms),
  // multiplied through by s: G = (2 zeta wn s^2 + wn^2 s + rho wn^3) /
  //                              (s^3 + (2 zeta wn + beta) s^2 + wn^2 s + rho wn^3).
  const std::complex<double> s(0.0, w);
  const double wn = 2.0 * kPi * m.bandwidth_hz;
  const double ki = m.integral_ratio * wn * wn * wn;
  const std::complex<double> num = 2.0 * m.damping * wn * s * s + wn * wn * s + ki;
  const std::complex<double> den = s * s * s + (2.0 * m.damping * wn + m.viscous_per_s) * s * s + wn * wn * s + ki;
  return num / den;
}

ControllerGains design_gains(const IdentifiedPlant& plant, const GainTargets& t) {
  require_positive("targets.force_bandwidth_hz", t.force_bandwidth_hz);
  require_positive("targets.damping", t.damping);
  require_positive("targets.gait_frequency_hz", t.gait_frequency_hz);
  require_positive("harness.stiffness_n_per_m", plant.harness.stiffness_n_per_m);
  require_positive("lift.bandwidth_hz", plant.lift.bandwidth_hz);
  if (t.damping >= 0.9) {
    std::ostringstream os;
    os << "design_gains: targets.damping (" << t.damping << ") must be below 0.9 (phase margin 100 * damping deg)";
    throw Error(os.str());
  }
  const LiftModel& lift = plant.lift;
  const double pm_target = 100.0 * t.damping;
  double w = 2.0 * kPi * t.force_bandwidth_hz;
  if (phase_margin_deg(lift, w) < pm_target) {
    // The phase margin falls with w here (delay and servo lag): bisect for the crossover that meets it.
    double lo = 1e-3, hi = w;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (phase_margin_deg(lift, mid) >= pm_target ? lo : hi) = mid;
    }
    w = lo;
  }
  ControllerGains g;
  g.force_gain_mps_per_n = w / (plant.harness.stiffness_n_per_m * std::abs(lift_response(lift, w)));
  g.force_bandwidth_hz = w / (2.0 * kPi);
  g.phase_margin_deg = phase_margin_deg(lift, w);
  // Group delay of the lift at the gait frequency, by a central difference of the phase.
  const double wg = 2.0 * kPi * t.gait_frequency_hz, dw = 1e-3 * wg;
  const double group = -(std::arg(lift_response(lift, wg + dw)) - std::arg(lift_response(lift, wg - dw))) / (2.0 * dw);
  g.position_preview_s = lift.delay_s + group;
  g.velocity_ff_gain = 1.0;
  return g;
}

}  // namespace bws::identification
