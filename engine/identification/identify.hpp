#pragma once
// System identification of the harness and lift from recorded step / sine-sweep
// responses (docs/identification.md), with Ceres.
//
// Inputs : one or more ResponseRecords (validated), IdentificationOptions.
// Outputs: IdentifiedPlant: harness stiffness k, damping c and force offset;
//          the lift model (transport delay, servo bandwidth, damping, ...); fit
//          residuals and solver reports.
// Two problems, because they share no parameter:
//  1. harness: F = k (z - z_p - L0) + c (z' - z_p') + f0 on the taut samples,
//     velocities by central differences of the measured positions;
//  2. lift: the grey-box lift model (lift_model.hpp) simulated inside the cost
//     functor against the encoder. The delay enters as a continuous parameter
//     through interpolation of the command, but the cost is not convex in it
//     (a wrong delay can be traded against servo lag locally), so a 1-D scan of
//     the delay with the other parameters solved by Ceres picks the basin, and
//     a final Ceres solve refines all parameters with the delay free.
// Offline code (allocates, may take a second); never on the control thread.

#include "identification/lift_model.hpp"
#include "identification/response_record.hpp"

#include <vector>

namespace bws::identification {

// Below these the records identify nothing (identify() refuses them).
inline constexpr double kMinPositionSpanM = 1e-3;  // commanded position, max over records
inline constexpr double kMinForceSpanN = 1.0;      // measured force, max over records

struct HarnessModel {
  double stiffness_n_per_m = 0.0;   // k [N/m]
  double damping_n_per_mps = 0.0;   // c [N s/m]
  double force_offset_n = 0.0;      // f0: load-cell offset minus k x (rest-length error) [N]
};

struct IdentificationOptions {
  double rest_length_m = 0.45;      // nominal L0 (HarnessConfig::rest_length_m) [m]
  double taut_force_n = 20.0;       // harness samples below this measured force are left out [N]
  double delay_scan_max_s = 0.020;  // scan the delay over [0, this] [s]
  double delay_scan_step_s = 0.004;
  int delay_scan_iterations = 6;    // Ceres iterations per scan point (it only has to find the basin)
  int substeps = 10;                // model integration steps per sample
  double position_sigma_m = 1e-5;   // scales the lift residuals [m]
  double force_sigma_n = 2.0;       // scales the harness residuals [N]
  double huber_n = 0.0;             // > 0: Huber loss on the harness residuals at this many sigma
  LiftModel initial{0.0, 10.0, 0.7, 0.1, 1.0 / 50.0, 2.0, 0.5};  // lift start point (delay is scanned)

  void validate() const;  // throws bws::Error naming the bad option and its value
};

struct IdentifiedPlant {
  HarnessModel harness;
  LiftModel lift;
  double harness_rms_residual_n = 0.0;
  double lift_rms_residual_m = 0.0;
  int harness_samples = 0;
  bool harness_converged = false;
  bool lift_converged = false;
};

// Throws bws::Error for an invalid record (validate()), no records, or too
// few taut harness samples.
IdentifiedPlant identify(const std::vector<ResponseRecord>& records, const IdentificationOptions& options = {});

// The two stages on their own.
HarnessModel identify_harness(const std::vector<ResponseRecord>& records, const IdentificationOptions& options,
                              double* rms_residual_n = nullptr, int* samples = nullptr, bool* converged = nullptr);
LiftModel identify_lift(const std::vector<ResponseRecord>& records, const IdentificationOptions& options,
                        double* rms_residual_m = nullptr, bool* converged = nullptr);

}  // namespace bws::identification
