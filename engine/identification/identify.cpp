#include "identification/identify.hpp"

#include "core/error.hpp"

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
  IdentifiedPlant out;
  out.harness = identify_harness(records, options, &out.harness_rms_residual_n, &out.harness_samples,
                                 &out.harness_converged);
  out.lift = identify_lift(records, options, &out.lift_rms_residual_m, &out.lift_converged);
  return out;
}

}  // namespace bws::identification
