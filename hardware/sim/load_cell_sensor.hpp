#pragma once
// The simulated harness load cell and its amplifier: the true harness force
// plus offset and seeded Gaussian noise, quantised to ADC counts
// (DeviceConfig::load_cell.counts_per_n) and clipped to the configured range
// with harness_force_t STATUS_OVER_RANGE / STATUS_UNDER_RANGE. Fault switches:
// stuck, forced over-range, stale (no new readings), NaN. No allocation.

#include "core/device_config.hpp"
#include "core/rng.hpp"
#include "hardware/sim/plant_parameters.hpp"

#include <cstdint>

namespace bws::sim {

struct LoadCellSample {
  int64_t t_ns = 0;       // when this reading was taken
  uint64_t sequence = 0;  // increments with every new reading
  double force_n = 0.0;   // counts / counts_per_n, or NaN under the NaN fault
  int32_t raw_counts = 0;
  int32_t status = 0;     // harness_force_t STATUS_* bits
};

struct LoadCellFaults {
  bool stuck = false;       // readings keep coming, frozen at the value when the fault began
  bool over_range = false;  // the amplifier saturates high
  bool stale = false;       // no new readings
  bool nan = false;         // the reading is not a number
};

class LoadCellSensor {
 public:
  LoadCellSensor(const LoadCellParameters& p, const LoadCellConfig& range, const Rng& rng);

  // Takes a reading of true_force_n at t_ns (called by the plant at the sensor rate).
  void sample(int64_t t_ns, double true_force_n);
  const LoadCellSample& latest() const { return latest_; }
  LoadCellFaults& faults() { return faults_; }
  const LoadCellFaults& faults() const { return faults_; }
  int64_t period_ns() const { return period_ns_; }

 private:
  LoadCellParameters p_;
  LoadCellConfig range_;
  Rng rng_;
  int64_t period_ns_;
  int32_t min_counts_, max_counts_;
  LoadCellSample latest_{};
  LoadCellFaults faults_{};
  bool was_stuck_ = false;
  int32_t stuck_counts_ = 0;
  int32_t stuck_status_ = 0;
};

}  // namespace bws::sim
