#include "hardware/sim/load_cell_sensor.hpp"

#include "bws/harness_force_t.hpp"

#include <cmath>
#include <limits>

namespace bws::sim {

LoadCellSensor::LoadCellSensor(const LoadCellParameters& p, const LoadCellConfig& range, const Rng& rng)
    : p_(p),
      range_(range),
      rng_(rng),
      period_ns_(std::llround(1e9 / p.rate_hz)),
      min_counts_(static_cast<int32_t>(std::lround(range.range_min_n * range.counts_per_n))),
      max_counts_(static_cast<int32_t>(std::lround(range.range_max_n * range.counts_per_n))) {}

void LoadCellSensor::sample(int64_t t_ns, double true_force_n) {
  // The noise stream advances with every reading, faulted or not, so a fault
  // does not shift the noise of the readings after it.
  const double noisy = true_force_n + p_.offset_n + p_.noise_sd_n * rng_.normal();
  if (faults_.stale) return;
  double counts = std::round(noisy * range_.counts_per_n);
  if (faults_.over_range || !std::isfinite(counts)) counts = static_cast<double>(max_counts_) + 1.0;
  if (faults_.stuck && !was_stuck_) {
    stuck_counts_ = latest_.raw_counts;
    stuck_status_ = latest_.status & ~harness_force_t::STATUS_NAN;
  }
  was_stuck_ = faults_.stuck;
  int32_t status = 0;
  int32_t raw = 0;
  if (faults_.stuck) {
    raw = stuck_counts_;
    status = stuck_status_;
  } else if (counts > max_counts_) {
    raw = max_counts_;
    status |= harness_force_t::STATUS_OVER_RANGE;
  } else if (counts < min_counts_) {
    raw = min_counts_;
    status |= harness_force_t::STATUS_UNDER_RANGE;
  } else {
    raw = static_cast<int32_t>(counts);
  }
  latest_.t_ns = t_ns;
  ++latest_.sequence;
  latest_.raw_counts = raw;
  latest_.force_n = static_cast<double>(raw) / range_.counts_per_n;
  if (faults_.nan) {
    latest_.force_n = std::numeric_limits<double>::quiet_NaN();
    status |= harness_force_t::STATUS_NAN;
  }
  latest_.status = status;
}

}  // namespace bws::sim
