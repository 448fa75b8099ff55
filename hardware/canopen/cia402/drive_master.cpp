#include "hardware/canopen/cia402/drive_master.hpp"

#include "core/error.hpp"
#include "hardware/canopen/cob_id.hpp"
#include "hardware/canopen/emcy.hpp"
#include "hardware/canopen/pdo_config.hpp"

#include <cstdio>
#include <utility>

namespace bws::cia402 {

namespace {
std::string hex4(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04X", v);
  return buf;
}

// Checked before the SDO client takes the clock by reference.
DriveOptions checked(DriveOptions o) {
  if (!canopen::valid_node_id(o.node_id))
    throw Error(o.name + ": CANopen node id " + std::to_string(o.node_id) + " is outside 1..127");
  if (!o.clock) throw Error(o.name + ": no clock given");
  if (o.activation_max_steps < 1)
    throw Error(o.name + ": activation_max_steps " + std::to_string(o.activation_max_steps) + " must be >= 1");
  if (o.first_contact_attempts < 1)
    throw Error(o.name + ": first_contact_attempts " + std::to_string(o.first_contact_attempts) + " must be >= 1");
  if (!(o.heartbeat_timeout_s > 0.0))
    throw Error(o.name + ": heartbeat_timeout_s " + std::to_string(o.heartbeat_timeout_s) + " must be > 0");
  return o;
}

canopen::PdoMapping mapping(std::initializer_list<canopen::PdoEntry> entries) {
  canopen::PdoMapping m;
  m.entries.assign(entries);
  m.validate();
  return m;
}
}  // namespace

DriveMaster::DriveMaster(can::Bus& bus, DriveOptions options, Mode mode)
    : bus_(bus),
      opt_(checked(std::move(options))),
      mode_(mode),
      sdo_(bus, *opt_.clock, opt_.node_id, sdo_options()),
      nmt_(bus) {
  if (opt_.sync_period_us > 0) sync_ = std::make_unique<canopen::SyncProducer>(bus, opt_.sync_period_us);

  const bool csv = mode == Mode::CyclicSynchronousVelocity;
  rpdo1_ = mapping({{obj::kControlword, 0, 16, false}, {csv ? obj::kTargetVelocity : obj::kTargetPosition, 0, 32, true}});
  rpdo2_ = mapping({{obj::kVelocityOffset, 0, 32, true}});
  tpdo1_ = mapping({{obj::kStatusword, 0, 16, false}, {obj::kPositionActual, 0, 32, true}});
  tpdo2_ = mapping({{obj::kVelocityActual, 0, 32, true}, {obj::kModesDisplay, 0, 8, true}});
}

canopen::SdoClientOptions DriveMaster::sdo_options() {
  canopen::SdoClientOptions s;
  s.timeout_us = opt_.sdo_timeout_us;
  s.between_polls = opt_.between_polls;
  // Frames that arrive while the SDO client waits (heartbeats, EMCY, PDOs)
  // are dispatched like those of poll(), not lost.
  s.other_frame = [this](const can::Frame& f) { dispatch(f); };
  return s;
}

void DriveMaster::fail(const std::string& message) {
  lifecycle_ = devices::Lifecycle::Error;
  throw Error(opt_.name + " (node " + std::to_string(opt_.node_id) + "): " + message);
}

void DriveMaster::send(const can::Frame& f) {
  if (!bus_.send(f)) ++st_.send_failures;
}

// Runs a blocking step; any SDO abort, timeout or refused send becomes a
// failure naming this drive and what it was doing.
template <class F>
auto DriveMaster::guarded(const char* what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error& e) {
    const std::string text = e.what();
    if (text.rfind(opt_.name + " (node ", 0) == 0) throw;  // already ours
    fail(std::string(what) + ": " + text);
  }
}

// ---------------------------------------------------------------- blocking ---

uint32_t DriveMaster::sdo_read(uint16_t index, uint8_t subindex) {
  return guarded("SDO", [&] { return static_cast<uint32_t>(sdo_.upload_unsigned(index, subindex)); });
}

void DriveMaster::sdo_write(uint16_t index, uint8_t subindex, uint32_t value, uint8_t size) {
  // Signed objects are written as their two's-complement bit pattern.
  const int64_t v = size == 4 ? static_cast<int64_t>(static_cast<int32_t>(value))
                              : size == 2 ? static_cast<int64_t>(static_cast<int16_t>(value & 0xFFFF))
                                          : static_cast<int64_t>(static_cast<int8_t>(value & 0xFF));
  guarded("SDO", [&] { sdo_.download_integer(index, subindex, v, size); });
}

void DriveMaster::configure() {
  lifecycle_ = devices::Lifecycle::Unconfigured;
  if (!nmt_.enter_pre_operational(opt_.node_id)) ++st_.send_failures;
  const uint8_t n = opt_.node_id;
  guarded("configure", [&] {
    for (int attempt = 1;; ++attempt) {
      try {
        sdo_.download_integer(obj::kModesOfOperation, 0, static_cast<int8_t>(mode_), 1);
        break;
      } catch (const canopen::SdoAbortError& e) {
        const bool silent = e.by_client() && e.code() == canopen::abort_code::kTimeout;
        if (!silent) throw;
        if (attempt >= opt_.first_contact_attempts)
          throw Error(std::string(e.what()) + ", " + std::to_string(attempt) + " attempts: no drive answers as node " +
                      std::to_string(n));
        if (!nmt_.enter_pre_operational(n)) ++st_.send_failures;
      }
    }
    const auto display = static_cast<int8_t>(sdo_.upload_signed(obj::kModesDisplay, 0));
    if (display != static_cast<int8_t>(mode_))
      fail(std::string("modes of operation display is ") + std::to_string(display) + " (" + mode_name(display) +
           ") after writing " + std::to_string(int(mode_)) + " (" + mode_name(int8_t(mode_)) + ")");
    using canopen::PdoKind;
    canopen::configure_pdo(sdo_, PdoKind::Rpdo, 1, canopen::rpdo_cob_id(1, n), rpdo1_);
    if (mode_ != Mode::CyclicSynchronousVelocity)
      canopen::configure_pdo(sdo_, PdoKind::Rpdo, 2, canopen::rpdo_cob_id(2, n), rpdo2_);
    canopen::configure_pdo(sdo_, PdoKind::Tpdo, 1, canopen::tpdo_cob_id(1, n), tpdo1_);
    canopen::configure_pdo(sdo_, PdoKind::Tpdo, 2, canopen::tpdo_cob_id(2, n), tpdo2_);
    sdo_.download_integer(obj::kHeartbeatTime, 0, opt_.heartbeat_time_ms, 2);
  });
  heartbeat_.watch(n, static_cast<int64_t>(opt_.heartbeat_timeout_s * 1e6));
  heartbeat_.arm(now_us());
  lifecycle_ = devices::Lifecycle::Configured;
}

void DriveMaster::activate() {
  if (lifecycle_ == devices::Lifecycle::Unconfigured) fail("activate() before configure()");
  if (!nmt_.start(opt_.node_id)) ++st_.send_failures;
  if (mode_ != Mode::CyclicSynchronousVelocity) {
    // Bumpless: the drive enables onto the position it is at.
    sdo_write(obj::kTargetPosition, 0, sdo_read(obj::kPositionActual, 0), 4);
  } else {
    sdo_write(obj::kTargetVelocity, 0, 0, 4);
  }
  uint16_t previous = last_cw_;
  DriveState state = DriveState::NotReadyToSwitchOn;
  uint16_t sw_raw = 0;
  for (int step = 0; step <= opt_.activation_max_steps; ++step) {
    sw_raw = static_cast<uint16_t>(sdo_read(obj::kStatusword, 0));
    if (!decode_statusword(sw_raw, state)) fail("statusword " + hex4(sw_raw) + " is none of the CiA 402 states");
    st_.state = state;
    st_.statusword = sw_raw;
    if (state == DriveState::OperationEnabled) {
      wanted_ = DriveState::OperationEnabled;
      reset_requested_ = false;
      last_cw_ = previous;
      lifecycle_ = devices::Lifecycle::Active;
      return;
    }
    if (step == opt_.activation_max_steps) break;
    const uint16_t c = plan_controlword(state, DriveState::OperationEnabled, previous);
    sdo_write(obj::kControlword, 0, c, 2);
    previous = c;
  }
  last_cw_ = previous;
  fail("did not reach operation enabled within " + std::to_string(opt_.activation_max_steps) +
       " state-machine steps; stuck in " + devices::drive_state_name(state) + " (statusword " + hex4(sw_raw) + ")");
}

void DriveMaster::deactivate() {
  wanted_ = DriveState::SwitchOnDisabled;
  sdo_write(obj::kControlword, 0, cw::kDisableVoltage, 2);
  last_cw_ = cw::kDisableVoltage;
  if (!nmt_.enter_pre_operational(opt_.node_id)) ++st_.send_failures;
  lifecycle_ = devices::Lifecycle::Configured;
}

uint16_t DriveMaster::wait_for_status_bits(uint16_t mask, int max_polls, const char* what) {
  uint16_t s = 0;
  for (int i = 0; i < max_polls; ++i) {
    s = static_cast<uint16_t>(sdo_read(obj::kStatusword, 0));
    DriveState state;
    if (decode_statusword(s, state) && state != DriveState::OperationEnabled)
      fail(std::string(what) + ": drive left operation enabled, now " + devices::drive_state_name(state) +
           " (statusword " + hex4(s) + ")");
    if (s & mask) return s;
  }
  fail(std::string(what) + " did not complete within " + std::to_string(max_polls) + " status polls (statusword " +
       hex4(s) + ")");
}

// ----------------------------------------------------------- control path ---

bool DriveMaster::poll() {
  const uint64_t tpdos_before = tpdo1_count_;
  can::Frame f;
  while (bus_.receive(f)) dispatch(f);
  heartbeat_.update(now_us());
  return tpdo1_count_ != tpdos_before;
}

void DriveMaster::dispatch(const can::Frame& f) {
  if (f.flags & (can::Frame::kExtended | can::Frame::kRemote | can::Frame::kError)) return;
  const canopen::CobInfo cob = canopen::classify_cob_id(f.id);
  if (cob.node != opt_.node_id) return;
  int64_t v[2] = {0, 0};
  switch (cob.kind) {
    case canopen::CobKind::Tpdo:
      if (cob.pdo_number == 1) {
        if (f.len != tpdo1_.payload_bytes() || !canopen::unpack_pdo(tpdo1_, f, v, 2)) { ++st_.malformed_frames; return; }
        const auto s = static_cast<uint16_t>(v[0]);
        DriveState decoded;
        if (decode_statusword(s, decoded)) st_.state = decoded; else ++st_.undecodable_statuswords;
        st_.statusword = s;
        st_.position_inc = static_cast<int32_t>(v[1]);
        st_.last_tpdo_us = now_us();
        ++tpdo1_count_;
      } else if (cob.pdo_number == 2) {
        if (f.len != tpdo2_.payload_bytes() || !canopen::unpack_pdo(tpdo2_, f, v, 2)) { ++st_.malformed_frames; return; }
        st_.velocity_inc = static_cast<int32_t>(v[0]);
        st_.mode_display = static_cast<int8_t>(v[1]);
      }
      return;
    case canopen::CobKind::Emcy: {
      canopen::Emcy e;
      if (!canopen::decode_emcy(f, e)) { ++st_.malformed_frames; return; }
      st_.error_code = e.code;
      ++st_.emcy_count;
      return;
    }
    case canopen::CobKind::Heartbeat:
      if (f.len != 1) { ++st_.malformed_frames; return; }
      heartbeat_.on_frame(f, now_us());
      return;
    default: return;  // SDO answers are the SDO client's; others are not ours
  }
}

uint16_t DriveMaster::next_controlword() {
  const DriveState s = st_.state;
  uint16_t c;
  if (s == DriveState::Fault || s == DriveState::FaultReactionActive) {
    wanted_ = DriveState::SwitchOnDisabled;  // after a fault only activate() enables again
    c = reset_requested_ ? plan_controlword(s, DriveState::SwitchOnDisabled, last_cw_) : cw::kDisableVoltage;
  } else {
    reset_requested_ = false;
    const bool running = s == DriveState::OperationEnabled || s == DriveState::QuickStopActive;
    // A drive that dropped out of operation by itself is not walked back up
    // with a stale setpoint: that takes activate(), which re-targets first.
    if (!running) wanted_ = DriveState::SwitchOnDisabled;
    c = plan_controlword(s, wanted_, last_cw_);
  }
  last_cw_ = c;
  return c;
}

void DriveMaster::send_rpdo(int n, const int64_t* values, size_t count) {
  const canopen::PdoMapping& m = n == 1 ? rpdo1_ : rpdo2_;
  can::Frame f;
  f.id = canopen::rpdo_cob_id(n, opt_.node_id);
  if (!canopen::pack_pdo(m, values, count, f)) return;
  send(f);
}

void DriveMaster::send_sync() {
  if (sync_) sync_->tick(now_us());
}

DriveStatus DriveMaster::status() const {
  DriveStatus s = st_;
  s.lifecycle = lifecycle_;
  const canopen::HeartbeatStatus& h = heartbeat_.status(opt_.node_id);
  s.heartbeat_ok = h.watched && h.seen && !h.lost;
  if (sync_) s.send_failures += sync_->send_failed();
  s.send_failures += nmt_.failed();
  return s;
}

}  // namespace bws::cia402
