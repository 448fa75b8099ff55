#pragma once
// devices::LoadCell straight on the simulated plant's load cell. A reading is
// fresh when the sensor produced a new one since the previous read() and the
// link delivers it; STATUS_STALE is set when the newest reading is older than
// DeviceConfig::watchdogs.force_stale_s. Fault injection: link faults here,
// sensor faults (stuck, over-range, stale, NaN) on Plant::load_cell().faults().
// read() does not allocate or throw.

#include "core/device_config.hpp"
#include "core/devices.hpp"
#include "hardware/sim/link_faults.hpp"
#include "hardware/sim/plant.hpp"

#include <cstdint>
#include <string>

namespace bws::sim {

class SimLoadCell final : public devices::LoadCell {
 public:
  SimLoadCell(Plant& plant, const DeviceConfig& config, std::string name = "sim_load_cell");

  std::string name() const override { return name_; }
  devices::Lifecycle lifecycle() const override { return lifecycle_; }
  void configure() override;
  void activate() override;  // throws bws::Error if unconfigured
  void deactivate() override;
  devices::ForceReading read() override;

  LinkFaults& link_faults() { return link_; }
  LoadCellFaults& sensor_faults() { return plant_.load_cell().faults(); }
  bool heartbeat_ok() const { return !link_.heartbeat_lost; }

 private:
  Plant& plant_;
  DeviceConfig config_;
  std::string name_;
  devices::Lifecycle lifecycle_ = devices::Lifecycle::Unconfigured;
  LinkFaults link_;
  devices::ForceReading last_{};
  uint64_t last_sequence_ = 0;
};

}  // namespace bws::sim
