#include "identification/identify.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace bws::identification {
namespace {

void require(bool ok, const char* key, double value, const char* rule) {
  if (ok) return;
  std::ostringstream os;
  os << "identification options: " << key << " (" << value << ") " << rule;
  throw Error(os.str());
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

void IdentificationOptions::validate() const {
  require(std::isfinite(rest_length_m) && rest_length_m >= 0.0, "rest_length_m", rest_length_m, "must be >= 0");
  require(std::isfinite(taut_force_n), "taut_force_n", taut_force_n, "must be finite");
  require(positive(delay_scan_max_s) && delay_scan_max_s <= 0.1, "delay_scan_max_s", delay_scan_max_s,
          "must be in (0, 0.1]");
  require(positive(delay_scan_step_s) && delay_scan_step_s <= delay_scan_max_s, "delay_scan_step_s",
          delay_scan_step_s, "must be in (0, delay_scan_max_s]");
  require(delay_scan_iterations >= 1, "delay_scan_iterations", delay_scan_iterations, "must be >= 1");
  require(substeps >= 1 && substeps <= 100, "substeps", substeps, "must be in [1, 100]");
  require(positive(position_sigma_m), "position_sigma_m", position_sigma_m, "must be positive");
  require(positive(force_sigma_n), "force_sigma_n", force_sigma_n, "must be positive");
  require(std::isfinite(huber_n) && huber_n >= 0.0, "huber_n", huber_n, "must be >= 0");
  require(positive(initial.bandwidth_hz), "initial.bandwidth_hz", initial.bandwidth_hz, "must be positive");
}

IdentifiedPlant identify(const std::vector<ResponseRecord>& records, const IdentificationOptions& options) {
  options.validate();
  if (records.empty()) throw Error("identification: no records");
  for (const ResponseRecord& r : records) validate(r);
  // A record that does not move the lift, or a harness that never loads,
  // identifies nothing: Ceres returns the starting values with a zero
  // residual, which looked like a perfect fit.
  double position_span = 0.0, force_span = 0.0;
  for (const ResponseRecord& r : records) {
    const auto [pmin, pmax] = std::minmax_element(r.commanded_position_m.begin(), r.commanded_position_m.end());
    const auto [fmin, fmax] = std::minmax_element(r.measured_force_n.begin(), r.measured_force_n.end());
    position_span = std::max(position_span, *pmax - *pmin);
    force_span = std::max(force_span, *fmax - *fmin);
  }
  if (position_span < kMinPositionSpanM || force_span < kMinForceSpanN) {
    std::ostringstream os;
    os << "identification: the records do not excite the plant (commanded position spans " << position_span * 1e3
       << " mm, need " << kMinPositionSpanM * 1e3 << "; measured force spans " << force_span << " N, need "
       << kMinForceSpanN << "): record a step or a sine sweep with the harness loaded";
    throw Error(os.str());
  }
  IdentifiedPlant out;
  out.harness = identify_harness(records, options, &out.harness_rms_residual_n, &out.harness_samples,
                                 &out.harness_converged);
  out.lift = identify_lift(records, options, &out.lift_rms_residual_m, &out.lift_converged);
  const double values[] = {out.harness.stiffness_n_per_m, out.harness.damping_n_per_mps, out.harness_rms_residual_n,
                           out.lift.bandwidth_hz, out.lift.damping, out.lift_rms_residual_m};
  for (double v : values)
    if (!std::isfinite(v)) {
      std::ostringstream os;
      os << "identification failed: the fit ended at non-finite values (harness k " << out.harness.stiffness_n_per_m
         << " N/m, c " << out.harness.damping_n_per_mps << " N s/m, rms " << out.harness_rms_residual_n
         << " N; lift bandwidth " << out.lift.bandwidth_hz << " Hz, rms " << out.lift_rms_residual_m
         << " m): check the records' units and sampling";
      throw Error(os.str());
    }
  return out;
}

}  // namespace bws::identification
