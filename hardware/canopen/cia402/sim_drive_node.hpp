#pragma once
// A simulated CiA 402 drive: one CANopen node on a bws::can::Bus in front of a
// simulated axis (hardware/sim/axis.hpp), the way a real drive's firmware sits
// in front of its power stage. In the style of lely-core's fake slave; the
// CiA 301 parts (object dictionary, SDO server, PDO objects and packing, EMCY
// layout) are bws_canopen's.
//
// Inputs  (bus): NMT, SYNC, RPDO1-2, SDO requests.
// Outputs (bus): SDO responses, TPDO1-2 after each SYNC (while operational),
//                heartbeat every 0x1017 ms, EMCY on entering fault / on reset.
// Axis:   set_enabled() per the state machine, set_target()/set_target_velocity()
//         per the mode of operation; the caller steps the axis itself.
//
// Object dictionary: 0x1001, 0x1017, 0x1400/01 0x1600/01 (RPDO1-2),
// 0x1800/01 0x1A00/01 (TPDO1-2), 0x603F, 0x6040, 0x6041, 0x605A, 0x6060/61,
// 0x6064, 0x606C, 0x607A, 0x607C, 0x6081, 0x6098, 0x60B1, 0x60FF. Modes: lift
// node 1 (profile position), 6 (homing, method 37 = current position), 8 (CSP);
// treadmill node 9 (CSV); other modes are refused with abort 0x06090030. PDOs
// start invalid with empty mappings: the master configures them by SDO, and
// the node takes the configured mappings when it is started (NMT start).
//
// Fault injection: stop the heartbeat, force a fault code, refuse to enable
// (stays switch on disabled), drop TPDOs.
//
// Step it with tick(t_us) from the simulation thread; it never blocks. (The
// bws_canopen dictionary stores values as byte vectors, so a tick does
// allocate: this is simulation-side code, not control-thread code.)

#include "hardware/can/bus.hpp"
#include "hardware/canopen/cia402/drive_objects.hpp"
#include "hardware/canopen/cia402/state_machine.hpp"
#include "hardware/canopen/nmt.hpp"
#include "hardware/canopen/object_dictionary.hpp"
#include "hardware/canopen/pdo.hpp"
#include "hardware/canopen/sdo_server.hpp"
#include "hardware/sim/axis.hpp"

#include <array>
#include <cstdint>

namespace bws::cia402 {

class SimDriveNode {
 public:
  static constexpr int kPdos = 2;  // RPDO1-2, TPDO1-2

  SimDriveNode(can::Bus& bus, uint8_t node_id, sim::PositionAxis& axis);  // lift: modes 1, 6, 8
  SimDriveNode(can::Bus& bus, uint8_t node_id, sim::VelocityAxis& axis);  // treadmill: mode 9

  void tick(int64_t t_us);

  // ---- fault injection ----
  void set_heartbeat_enabled(bool on) { heartbeat_enabled_ = on; }
  void inject_fault(uint16_t error_code) { injected_fault_ = error_code; }  // latches until fault reset
  void set_refuse_enable(bool on) { refuse_enable_ = on; }
  void set_drop_tpdo(bool on) { drop_tpdo_ = on; }

  // ---- observation (tests, console) ----
  uint8_t node_id() const { return node_; }
  DriveState state() const { return state_; }
  canopen::NmtState nmt_state() const { return nmt_; }
  uint16_t statusword() const { return static_cast<uint16_t>(od_.get_int(obj::kStatusword, 0)); }
  int8_t mode_display() const { return static_cast<int8_t>(od_.get_int(obj::kModesDisplay, 0)); }
  uint64_t malformed_frames() const { return malformed_; }
  uint64_t syncs() const { return syncs_; }
  const canopen::PdoMapping& tpdo_mapping(int n) const { return tpdo_[n - 1].mapping; }
  const canopen::ObjectDictionary& dictionary() const { return od_; }

 private:
  struct Pdo {
    canopen::PdoMapping mapping;
    uint32_t cob_id = 0;
    bool valid = false;
    bool pending = false;   // RPDO received since the last SYNC
    can::Frame frame;
  };

  SimDriveNode(can::Bus& bus, uint8_t node_id, sim::PositionAxis* pos, sim::VelocityAxis* vel);
  void handle(const can::Frame& f);
  void take_pdo_configuration();
  void on_sync();
  void run_state_machine();
  void run_mode(double dt_s);
  void update_actuals(double dt_s);
  void send_tpdos();
  void boot();
  uint16_t axis_fault() const;
  void send_emcy(uint16_t code, uint8_t error_register);
  int64_t get(uint16_t index) const { return od_.get_int(index, 0); }
  void set(uint16_t index, int64_t value) { od_.set_int(index, 0, value); }

  can::Bus& bus_;
  uint8_t node_;
  sim::PositionAxis* pos_axis_;
  sim::VelocityAxis* vel_axis_;
  canopen::ObjectDictionary od_;
  canopen::SdoServer sdo_;
  std::array<Pdo, kPdos> rpdo_{};
  std::array<Pdo, kPdos> tpdo_{};

  canopen::NmtState nmt_ = canopen::NmtState::BootUp;
  DriveState state_ = DriveState::NotReadyToSwitchOn;
  uint16_t previous_cw_ = 0;
  bool booted_ = false;
  bool sync_seen_ = false;

  int64_t last_t_us_ = 0;
  int64_t last_heartbeat_us_ = 0;
  double home_offset_m_ = 0.0;      // reported position = encoder + this (homing)
  double belt_position_m_ = 0.0;    // integrated, treadmill only
  double hold_position_m_ = 0.0;    // quick stop hold target (encoder frame)
  double pp_command_m_ = 0.0;       // profile position ramp (encoder frame)
  double pp_goal_m_ = 0.0;
  bool pp_acknowledged_ = false;
  bool homing_attained_ = false;
  bool homing_error_ = false;

  bool heartbeat_enabled_ = true;
  uint16_t injected_fault_ = 0;
  uint16_t latched_fault_ = 0;
  bool refuse_enable_ = false;
  bool drop_tpdo_ = false;
  uint64_t malformed_ = 0;
  uint64_t syncs_ = 0;
};

}  // namespace bws::cia402
