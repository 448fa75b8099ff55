#pragma once
// Load cell over CAN (docs/imu-can.md, "Load cell"), bit-exact:
//
//   FORCE  COB-ID 0x180 + node (TPDO1), DLC 8, one frame per reading
//     bytes 0-3  force [mN], int32 LE (positive = harness carries load)
//     bytes 4-6  raw amplifier reading [ADC counts], int24 LE, saturated
//     byte  7    bits 0-3: harness_force_t STATUS_* (over-range 1, under-range 2,
//                stale 4, NaN 8); bits 4-7: sequence counter 0..15
//
// LoadCellCanNode (device side) wraps any devices::LoadCell and publishes its
// fresh readings; CanLoadCell (engine side) is the devices::LoadCell that
// reads them back, flags STATUS_STALE when no frame arrived within the stale
// time (WatchdogConfig::force_stale_s), and counts wrong-DLC frames and
// sequence gaps. read() is control-thread safe: no allocation, no throw.

#include "core/clock.hpp"
#include "core/devices.hpp"
#include "hardware/can/bus.hpp"

#include <cstdint>
#include <string>

namespace bws::devices {

inline constexpr uint32_t load_cell_cob_id(uint8_t node) { return 0x180u + node; }

can::Frame encode_force(uint8_t node, const ForceReading& r, uint8_t sequence);
// False (out untouched) for a frame of the wrong id or length.
bool decode_force(uint8_t node, const can::Frame& f, ForceReading& out, uint8_t& sequence);

class LoadCellCanNode {
 public:
  LoadCellCanNode(can::Bus& bus, uint8_t node_id, LoadCell& cell);
  // Reads the wrapped cell; a fresh reading is sent. Returns whether one was.
  bool tick();
  uint64_t send_failures() const { return send_failures_; }

 private:
  can::Bus& bus_;
  uint8_t node_;
  LoadCell& cell_;
  uint8_t sequence_ = 0;
  uint64_t send_failures_ = 0;
};

struct CanLoadCellStats {
  uint64_t frames = 0;
  uint64_t wrong_length = 0;
  uint64_t sequence_gaps = 0;   // readings missing by the 4-bit counter
};

class CanLoadCell final : public LoadCell {
 public:
  // Throws bws::Error for a node id outside 1..127 or stale_s <= 0.
  CanLoadCell(can::Bus& bus, uint8_t node_id, const Clock& clock, double stale_s, std::string name = "load_cell");

  std::string name() const override { return name_; }
  Lifecycle lifecycle() const override { return lifecycle_; }
  void configure() override { lifecycle_ = Lifecycle::Configured; }
  void activate() override;
  void deactivate() override { lifecycle_ = Lifecycle::Configured; }
  ForceReading read() override;
  const CanLoadCellStats& stats() const { return stats_; }

 private:
  can::Bus& bus_;
  uint8_t node_;
  const Clock& clock_;
  int64_t stale_us_;
  std::string name_;
  Lifecycle lifecycle_ = Lifecycle::Unconfigured;
  ForceReading last_;
  bool have_ = false;
  int64_t last_rx_us_ = 0;
  int64_t active_since_us_ = 0;
  uint8_t last_seq_ = 0;
  CanLoadCellStats stats_;
};

}  // namespace bws::devices
