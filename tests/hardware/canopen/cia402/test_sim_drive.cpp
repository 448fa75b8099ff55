// The simulated CiA 402 drive node, driven from a raw master endpoint with
// bws_canopen's SDO client: SDO answers and CiA 301 aborts, PDO configuration,
// RPDO consumed on SYNC, wrong-DLC PDOs counted and ignored, heartbeat period,
// EMCY on fault and on reset.
#include "drive_rig.hpp"
#include "hardware/canopen/cob_id.hpp"
#include "hardware/canopen/pdo_config.hpp"
#include "hardware/canopen/sdo_client.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace bws::cia402 {
namespace {

using testing::DriveRig;
using testing::ServoAxis;
using canopen::abort_code::kDeviceState;
using canopen::abort_code::kInvalidValue;
using canopen::abort_code::kLengthMismatch;
using canopen::abort_code::kNoObject;
using canopen::abort_code::kReadOnly;

struct RawMaster {
  explicit RawMaster(DriveRig<ServoAxis>& r) : rig(r), sdo(*r.master_port, r.clock, 1, sdo_options(r)) {
    rig.step();  // boot
  }
  static canopen::SdoClientOptions sdo_options(DriveRig<ServoAxis>& r) {
    canopen::SdoClientOptions o;
    o.timeout_us = 50'000;
    o.between_polls = [&r] { r.service(); };
    return o;
  }
  uint32_t abort_of(const std::function<void()>& f) {
    try {
      f();
    } catch (const canopen::SdoAbortError& e) {
      return e.code();
    }
    return 0;
  }
  std::vector<can::Frame> drain() {
    std::vector<can::Frame> out;
    can::Frame f;
    while (rig.master_port->receive(f)) out.push_back(f);
    return out;
  }
  void send(uint32_t id, std::vector<uint8_t> data) {
    can::Frame f;
    f.id = id;
    f.len = static_cast<uint8_t>(data.size());
    for (size_t i = 0; i < data.size(); ++i) f.data[i] = data[i];
    rig.master_port->send(f);
  }
  DriveRig<ServoAxis>& rig;
  canopen::SdoClient sdo;
};

TEST(SimDriveNode, BootsIntoPreOperationalWithBootUpHeartbeat) {
  DriveRig<ServoAxis> rig;
  RawMaster m(rig);
  const auto frames = m.drain();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].id, 0x701u);
  EXPECT_EQ(frames[0].data[0], 0x00);
  EXPECT_EQ(rig.node.nmt_state(), canopen::NmtState::PreOperational);
  EXPECT_EQ(rig.node.state(), DriveState::SwitchOnDisabled);
}

TEST(SimDriveNode, AnswersSdoAndAbortsWithCia301Codes) {
  DriveRig<ServoAxis> rig;
  RawMaster m(rig);
  EXPECT_EQ(m.sdo.upload_unsigned(obj::kStatusword, 0), 0x0240u);  // switch on disabled + remote
  EXPECT_EQ(m.abort_of([&] { m.sdo.download_integer(obj::kModesOfOperation, 0, 9, 1); }), kInvalidValue)
      << "CSV on a lift";
  EXPECT_EQ(m.abort_of([&] { m.sdo.download_integer(obj::kStatusword, 0, 0, 2); }), kReadOnly);
  EXPECT_EQ(m.abort_of([&] { m.sdo.upload_unsigned(0x2000, 0); }), kNoObject);
  EXPECT_EQ(m.abort_of([&] { m.sdo.download_integer(obj::kControlword, 0, 6, 4); }), kLengthMismatch);
  // The mapping of a valid PDO cannot change (CiA 301).
  canopen::PdoMapping map;
  map.entries = {{obj::kStatusword, 0, 16, false}};
  canopen::configure_pdo(m.sdo, canopen::PdoKind::Tpdo, 1, 0x181, map);
  EXPECT_EQ(m.abort_of([&] { m.sdo.download_integer(0x1A00, 0, 0, 1); }), kDeviceState);
}

TEST(SimDriveNode, RpdoTakesEffectOnSyncAndWrongDlcIsCountedAndIgnored) {
  DriveRig<ServoAxis> rig;
  RawMaster m(rig);
  canopen::PdoMapping cw_map, sw_map;
  cw_map.entries = {{obj::kControlword, 0, 16, false}};
  sw_map.entries = {{obj::kStatusword, 0, 16, false}};
  canopen::configure_pdo(m.sdo, canopen::PdoKind::Rpdo, 1, 0x201, cw_map);
  canopen::configure_pdo(m.sdo, canopen::PdoKind::Tpdo, 1, 0x181, sw_map);
  m.send(0x000, {0x01, 0x01});  // NMT start node 1
  rig.step();
  EXPECT_EQ(rig.node.nmt_state(), canopen::NmtState::Operational);

  m.send(0x201, {0x06, 0x00});  // shutdown
  rig.step();
  EXPECT_EQ(rig.node.state(), DriveState::SwitchOnDisabled) << "an RPDO waits for SYNC";
  m.drain();
  m.send(0x080, {});
  rig.step();
  EXPECT_EQ(rig.node.state(), DriveState::ReadyToSwitchOn);
  const auto frames = m.drain();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].id, 0x181u);
  EXPECT_EQ(frames[0].len, 2);
  EXPECT_EQ(frames[0].data[0] & 0x6F, 0x21);

  m.send(0x201, {0x07, 0x00, 0x00});  // wrong DLC for a 16-bit mapping
  m.send(0x080, {});
  rig.step();
  EXPECT_EQ(rig.node.malformed_frames(), 1u);
  EXPECT_EQ(rig.node.state(), DriveState::ReadyToSwitchOn);
}

TEST(SimDriveNode, HeartbeatAtItsPeriodAndStopsWhenInjected) {
  DriveRig<ServoAxis> rig;
  RawMaster m(rig);
  m.sdo.download_integer(obj::kHeartbeatTime, 0, 10, 2);
  m.drain();
  int beats = 0;
  for (int i = 0; i < 100; ++i) {
    rig.step();
    for (const auto& f : m.drain()) beats += f.id == 0x701u && f.data[0] == 0x7F;
  }
  EXPECT_NEAR(beats, 10, 1);  // 100 ms at 10 ms
  rig.node.set_heartbeat_enabled(false);
  for (int i = 0; i < 100; ++i) rig.step();
  EXPECT_TRUE(m.drain().empty());
}

TEST(SimDriveNode, InjectedFaultSendsEmcyAndResetSendsErrorReset) {
  DriveRig<ServoAxis> rig;
  RawMaster m(rig);
  m.drain();
  rig.node.inject_fault(0x8611);
  rig.step();
  EXPECT_EQ(rig.node.state(), DriveState::FaultReactionActive);
  rig.step();
  EXPECT_EQ(rig.node.state(), DriveState::Fault);
  auto frames = m.drain();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].id, 0x081u);
  EXPECT_EQ(frames[0].data[0] | (frames[0].data[1] << 8), 0x8611);
  EXPECT_EQ(m.sdo.upload_unsigned(obj::kErrorCode, 0), 0x8611u);
  m.sdo.download_integer(obj::kControlword, 0, 0x80, 2);
  rig.step();
  EXPECT_EQ(rig.node.state(), DriveState::SwitchOnDisabled);
  frames = m.drain();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].id, 0x081u);
  EXPECT_EQ(frames[0].data[0] | (frames[0].data[1] << 8), 0x0000);
}

}  // namespace
}  // namespace bws::cia402
