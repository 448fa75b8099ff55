#include "hardware/devices/load_cell_can.hpp"

#include "bws/harness_force_t.hpp"
#include "core/error.hpp"

#include <cmath>

namespace bws::devices {

namespace {
constexpr int32_t kInt24Max = (1 << 23) - 1, kInt24Min = -(1 << 23);
}

can::Frame encode_force(uint8_t node, const ForceReading& r, uint8_t sequence) {
  can::Frame f;
  f.id = load_cell_cob_id(node);
  f.len = 8;
  int32_t status = r.status & 0x0F;
  int32_t mn = 0;
  if (std::isfinite(r.force_n)) {
    const double v = std::nearbyint(r.force_n * 1000.0);
    mn = v > 2147483647.0 ? INT32_MAX : v < -2147483648.0 ? INT32_MIN : static_cast<int32_t>(v);
  } else {
    status |= bws::harness_force_t::STATUS_NAN;
  }
  const int32_t raw = r.raw_counts > kInt24Max ? kInt24Max : r.raw_counts < kInt24Min ? kInt24Min : r.raw_counts;
  for (int i = 0; i < 4; ++i) f.data[i] = static_cast<uint8_t>(static_cast<uint32_t>(mn) >> (8 * i));
  for (int i = 0; i < 3; ++i) f.data[4 + i] = static_cast<uint8_t>(static_cast<uint32_t>(raw) >> (8 * i));
  f.data[7] = static_cast<uint8_t>((status & 0x0F) | ((sequence & 0x0F) << 4));
  return f;
}

bool decode_force(uint8_t node, const can::Frame& f, ForceReading& out, uint8_t& sequence) {
  if (f.id != load_cell_cob_id(node) || f.len != 8 || (f.flags & (can::Frame::kRemote | can::Frame::kExtended)))
    return false;
  const uint32_t mn = uint32_t(f.data[0]) | (uint32_t(f.data[1]) << 8) | (uint32_t(f.data[2]) << 16) |
                      (uint32_t(f.data[3]) << 24);
  uint32_t raw = uint32_t(f.data[4]) | (uint32_t(f.data[5]) << 8) | (uint32_t(f.data[6]) << 16);
  if (raw & 0x800000u) raw |= 0xFF000000u;  // sign-extend 24 -> 32 bits
  out.force_n = static_cast<int32_t>(mn) / 1000.0;
  out.raw_counts = static_cast<int32_t>(raw);
  out.status = f.data[7] & 0x0F;
  sequence = static_cast<uint8_t>(f.data[7] >> 4);
  return true;
}

LoadCellCanNode::LoadCellCanNode(can::Bus& bus, uint8_t node_id, LoadCell& cell)
    : bus_(bus), node_(node_id), cell_(cell) {}

bool LoadCellCanNode::tick() {
  const ForceReading r = cell_.read();
  if (!r.fresh) return false;
  if (!bus_.send(encode_force(node_, r, sequence_))) {
    ++send_failures_;
    return false;
  }
  sequence_ = static_cast<uint8_t>((sequence_ + 1) & 0x0F);
  return true;
}

CanLoadCell::CanLoadCell(can::Bus& bus, uint8_t node_id, const Clock& clock, double stale_s, std::string name)
    : bus_(bus), node_(node_id), clock_(clock), stale_us_(static_cast<int64_t>(stale_s * 1e6)), name_(std::move(name)) {
  if (node_id < 1 || node_id > 127)
    throw Error(name_ + ": CANopen node id " + std::to_string(node_id) + " is outside 1..127");
  if (!(stale_s > 0.0)) throw Error(name_ + ": stale time " + std::to_string(stale_s) + " s must be > 0");
}

void CanLoadCell::activate() {
  lifecycle_ = Lifecycle::Active;
  active_since_us_ = clock_.now_ns() / 1000;
}

ForceReading CanLoadCell::read() {
  const int64_t now = clock_.now_ns() / 1000;
  bool fresh = false;
  can::Frame f;
  while (bus_.receive(f)) {
    if (f.id != load_cell_cob_id(node_)) continue;
    ForceReading r;
    uint8_t seq = 0;
    if (!decode_force(node_, f, r, seq)) {
      ++stats_.wrong_length;
      continue;
    }
    if (have_) stats_.sequence_gaps += static_cast<uint8_t>((seq - last_seq_ - 1) & 0x0F);
    last_seq_ = seq;
    r.t_us = f.t_us != 0 ? f.t_us : now;
    last_ = r;
    have_ = true;
    last_rx_us_ = now;
    fresh = true;
    ++stats_.frames;
  }
  ForceReading out = last_;
  out.fresh = fresh;
  const int64_t since = have_ ? last_rx_us_ : active_since_us_;
  if (!have_ || now - since > stale_us_) out.status |= bws::harness_force_t::STATUS_STALE;
  return out;
}

}  // namespace bws::devices
