#pragma once
// The master side of one CiA 402 drive on a bws::can::Bus, shared by the lift
// (CSP) and treadmill (CSV) drivers: SDO configuration, the state-machine walk
// to operation enabled, and per-tick PDO exchange with heartbeat and EMCY
// monitoring.
//
// Blocking part (configure/activate/deactivate, sdo_*): SDO traffic through
// bws_canopen's SdoClient, never on the control thread. While it waits it
// calls Options::between_polls and sleeps on the clock (a SimClock advances):
// tests step the simulated nodes from the hook. Every wait is bounded (SDO
// timeout, activation step count, status poll count), so a silent or stuck
// drive ends in a bws::Error that names the node and the state it is stuck
// in, never in a hang.
//
// Control-thread part (poll, send_*, controlword, status): no allocation, no
// blocking, no exceptions. Problems are reported through status().
// PDO packing is bws_canopen's pack_pdo/unpack_pdo on mappings built once in
// configure(); heartbeat monitoring is its HeartbeatConsumer, SYNC its
// SyncProducer, EMCY its decoder.
//
// PDO layout it configures (docs/cia402.md):
//   RPDO1 0x200+n: controlword 0x6040 (u16) + setpoint (i32: 0x607A or 0x60FF)  6 bytes
//   RPDO2 0x300+n: velocity offset 0x60B1 (i32)  4 bytes (lift only)
//   TPDO1 0x180+n: statusword 0x6041 (u16) + position actual 0x6064 (i32)        6 bytes
//   TPDO2 0x280+n: velocity actual 0x606C (i32) + modes display 0x6061 (i8)      5 bytes

#include "core/clock.hpp"
#include "core/devices.hpp"
#include "hardware/can/bus.hpp"
#include "hardware/canopen/cia402/drive_objects.hpp"
#include "hardware/canopen/cia402/state_machine.hpp"
#include "hardware/canopen/heartbeat_consumer.hpp"
#include "hardware/canopen/nmt.hpp"
#include "hardware/canopen/pdo.hpp"
#include "hardware/canopen/sdo_client.hpp"
#include "hardware/canopen/sync_producer.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace bws::cia402 {

struct DriveOptions {
  std::string name = "drive";     // used in every error message, e.g. "lift"
  uint8_t node_id = 1;
  Clock* clock = nullptr;         // session clock: SDO waits, heartbeat timeout, time stamps
  std::function<void()> between_polls;  // called while a blocking call waits (tests: step the nodes)
  int64_t sdo_timeout_us = 100'000;     // per SDO answer
  // A node still booting when the session starts (a rig switched on with the
  // PC, a simulated rig just started) answers its first SDO late: the first
  // request of configure() is sent this many times when it times out (an
  // abort from the node is an answer, and fails at once).
  int first_contact_attempts = 10;
  int activation_max_steps = 12;  // state-machine steps to reach operation enabled
  uint16_t heartbeat_time_ms = 20;      // written to the node's 0x1017
  double heartbeat_timeout_s = 0.10;    // consumer timeout (WatchdogConfig::heartbeat_timeout_s)
  int64_t sync_period_us = 1000;  // SYNC after the RPDOs at this period; 0: another producer owns SYNC
};

// Non-throwing snapshot of everything the control path knows about the drive.
struct DriveStatus {
  devices::Lifecycle lifecycle = devices::Lifecycle::Unconfigured;
  DriveState state = DriveState::NotReadyToSwitchOn;
  uint16_t statusword = 0;
  uint16_t error_code = 0;          // last EMCY error code (0 after an error-reset EMCY)
  bool heartbeat_ok = false;
  int32_t position_inc = 0;
  int32_t velocity_inc = 0;
  int8_t mode_display = 0;
  int64_t last_tpdo_us = 0;
  uint64_t malformed_frames = 0;    // wrong DLC for a PDO / EMCY / heartbeat: counted, ignored
  uint64_t undecodable_statuswords = 0;
  uint64_t send_failures = 0;       // Bus::send returned false
  uint64_t emcy_count = 0;
};

class DriveMaster {
 public:
  DriveMaster(can::Bus& bus, DriveOptions options, Mode mode);

  // ---- blocking (never on the control thread) ----
  void configure();   // NMT pre-operational, mode of operation, PDO mappings, heartbeat time
  void activate();    // NMT start, target := actual, state-machine walk to operation enabled
  void deactivate();  // disable voltage (brake holds), NMT pre-operational
  uint32_t sdo_read(uint16_t index, uint8_t subindex);
  void sdo_write(uint16_t index, uint8_t subindex, uint32_t value, uint8_t size);
  // Polls the statusword by SDO until (statusword & mask) != 0, bounded; fails
  // if the drive leaves operation enabled meanwhile.
  uint16_t wait_for_status_bits(uint16_t mask, int max_polls, const char* what);
  [[noreturn]] void fail(const std::string& message);  // lifecycle := Error, throws "name (node n): message"

  // ---- control thread ----
  // Drains the bus: TPDOs, EMCY, heartbeat. Returns true if a TPDO1 arrived.
  bool poll();
  // Controlword for this tick: holds operation enabled, or quick stop, or the
  // fault-reset edge; never re-enables by itself after a fault or a drop-out.
  uint16_t next_controlword();
  void request_quick_stop() { wanted_ = DriveState::QuickStopActive; }
  void request_fault_reset() { reset_requested_ = true; }
  // RPDO n (1 or 2) with one value per mapped object, packed by its mapping.
  void send_rpdo(int n, const int64_t* values, size_t count);
  void send_sync();  // if this driver produces SYNC and one is due
  DriveStatus status() const;
  int64_t now_us() const { return opt_.clock ? opt_.clock->now_ns() / 1000 : 0; }

  const DriveOptions& options() const { return opt_; }
  devices::Lifecycle lifecycle() const { return lifecycle_; }
  Mode mode() const { return mode_; }
  void set_mode(Mode m) { mode_ = m; }

 private:
  void dispatch(const can::Frame& f);
  canopen::SdoClientOptions sdo_options();
  void send(const can::Frame& f);
  template <class F> auto guarded(const char* what, F&& f) -> decltype(f());

  can::Bus& bus_;
  DriveOptions opt_;
  Mode mode_;
  devices::Lifecycle lifecycle_ = devices::Lifecycle::Unconfigured;
  DriveState wanted_ = DriveState::SwitchOnDisabled;
  bool reset_requested_ = false;
  uint16_t last_cw_ = 0;

  canopen::SdoClient sdo_;
  canopen::NmtMaster nmt_;
  canopen::HeartbeatConsumer heartbeat_;
  std::unique_ptr<canopen::SyncProducer> sync_;
  canopen::PdoMapping rpdo1_, rpdo2_, tpdo1_, tpdo2_;
  DriveStatus st_;
  uint64_t tpdo1_count_ = 0;
};

}  // namespace bws::cia402
