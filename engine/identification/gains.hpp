#pragma once
// Controller gains from the identified plant (docs/identification.md, "Gains").
//
// Force loop (constant BWS through the position-controlled lift, an admittance
// law): u' = K_F (F_ref - F). With the identified lift response G(s) (from the
// command, with its velocity feed-forward, to the position), the delay tau and
// the harness stiffness k, the loop is L(s) = K_F k G(s) e^{-s tau} / s.
//   * phase-margin target PM = 100 * damping degrees (the classical zeta ~ PM/100
//     rule for a loop that behaves like a second-order closed loop);
//   * crossover w_c = 2 pi * target bandwidth, lowered (bisection) until the
//     phase margin at w_c reaches PM;
//   * K_F = w_c / (k |G(j w_c)|), so |L(j w_c)| = 1.
// Position loop (VCHA): the reference is known one gait cycle ahead, so the
// command is the reference previewed by the lift's low-frequency lag
// T_p = tau - d(arg G)/dw at the gait frequency, with velocity feed-forward 1.

#include "identification/identify.hpp"

#include <complex>

namespace bws::identification {

struct GainTargets {
  double force_bandwidth_hz = 3.0;  // wanted force-loop crossover [Hz]
  double damping = 0.6;             // wanted closed-loop damping ratio [1]
  double gait_frequency_hz = 1.0;   // where the position preview is evaluated [Hz]
};

struct ControllerGains {
  double force_gain_mps_per_n = 0.0;  // K_F [m/s per N]
  double force_bandwidth_hz = 0.0;    // achieved crossover [Hz]
  double phase_margin_deg = 0.0;      // at that crossover [deg]
  double position_preview_s = 0.0;    // T_p [s]
  double velocity_ff_gain = 1.0;      // velocity feed-forward gain [1]
};

// The identified lift's response G(j w) from command to position (with velocity feed-forward).
std::complex<double> lift_response(const LiftModel& lift, double w_rad_s);

// Throws bws::Error for non-positive or non-finite targets or an identified model
// without positive stiffness or bandwidth.
ControllerGains design_gains(const IdentifiedPlant& plant, const GainTargets& targets = {});

}  // namespace bws::identification
