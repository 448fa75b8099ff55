#include "hardware/simcan/sim_frames.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bws::simcan {
namespace {

void put(can::Frame& f, int at, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) f.data[at + i] = static_cast<uint8_t>(v >> (8 * i));
}
uint64_t get(const can::Frame& f, int at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= uint64_t(f.data[at + i]) << (8 * i);
  return v;
}
can::Frame frame(SimFrame kind, uint8_t len) {
  can::Frame f;
  f.id = static_cast<uint32_t>(kind);
  f.len = len;
  return f;
}
bool is(const can::Frame& f, SimFrame kind, uint8_t len) {
  return is_sim_frame(f) && f.id == static_cast<uint32_t>(kind) && f.len == len;
}
int32_t saturate(double v) {
  if (!std::isfinite(v)) return 0;
  const double r = std::round(v);
  return static_cast<int32_t>(std::clamp(r, double(std::numeric_limits<int32_t>::min()),
                                         double(std::numeric_limits<int32_t>::max())));
}

}  // namespace

bool is_sim_frame(const can::Frame& f) {
  return !(f.flags & (can::Frame::kExtended | can::Frame::kRemote | can::Frame::kError)) &&
         f.id >= static_cast<uint32_t>(SimFrame::Pelvis) && f.id <= static_cast<uint32_t>(SimFrame::End);
}
SimFrame sim_kind(const can::Frame& f) { return static_cast<SimFrame>(f.id); }

can::Frame encode(const PelvisSample& v) {
  can::Frame f = frame(SimFrame::Pelvis, 8);
  put(f, 0, v.t_us, 4);
  put(f, 4, static_cast<uint32_t>(v.height_um), 4);
  return f;
}
can::Frame encode(const StepRequest& v) {
  can::Frame f = frame(SimFrame::Step, 8);
  put(f, 0, v.node_advance_us, 4);
  put(f, 4, v.plant_advance_us, 2);
  put(f, 6, v.sequence, 2);
  return f;
}
can::Frame encode(const Truth& v) {
  can::Frame f = frame(SimFrame::Truth, 8);
  put(f, 0, static_cast<uint32_t>(v.force_mn), 4);
  put(f, 4, static_cast<uint32_t>(v.pelvis_um), 4);
  return f;
}
can::Frame encode(const Ack& v) {
  can::Frame f = frame(SimFrame::Ack, 6);
  put(f, 0, static_cast<uint32_t>(v.lift_um), 4);
  put(f, 4, v.sequence, 2);
  return f;
}
can::Frame encode_fault(uint8_t index) {
  can::Frame f = frame(SimFrame::Fault, 1);
  f.data[0] = index;
  return f;
}
can::Frame encode(const Body& v) {
  can::Frame f = frame(SimFrame::Body, 8);
  put(f, 0, v.mass_g, 4);
  put(f, 4, static_cast<uint32_t>(v.standing_pelvis_um), 4);
  return f;
}
can::Frame encode_seed(uint64_t seed) {
  can::Frame f = frame(SimFrame::Seed, 8);
  put(f, 0, seed, 8);
  return f;
}
can::Frame encode(const Start& v) {
  can::Frame f = frame(SimFrame::Start, 8);
  put(f, 0, static_cast<uint32_t>(v.initial_lift_um), 4);
  put(f, 4, v.token, 4);
  return f;
}
can::Frame encode(const Ready& v) {
  can::Frame f = frame(SimFrame::Ready, 5);
  put(f, 0, v.token, 4);
  f.data[4] = v.faults;
  return f;
}
can::Frame encode_end(uint32_t token) {
  can::Frame f = frame(SimFrame::End, 4);
  put(f, 0, token, 4);
  return f;
}

bool decode(const can::Frame& f, PelvisSample& out) {
  if (!is(f, SimFrame::Pelvis, 8)) return false;
  out.t_us = static_cast<uint32_t>(get(f, 0, 4));
  out.height_um = static_cast<int32_t>(get(f, 4, 4));
  return true;
}
bool decode(const can::Frame& f, StepRequest& out) {
  if (!is(f, SimFrame::Step, 8)) return false;
  out.node_advance_us = static_cast<uint32_t>(get(f, 0, 4));
  out.plant_advance_us = static_cast<uint16_t>(get(f, 4, 2));
  out.sequence = static_cast<uint16_t>(get(f, 6, 2));
  return true;
}
bool decode(const can::Frame& f, Truth& out) {
  if (!is(f, SimFrame::Truth, 8)) return false;
  out.force_mn = static_cast<int32_t>(get(f, 0, 4));
  out.pelvis_um = static_cast<int32_t>(get(f, 4, 4));
  return true;
}
bool decode(const can::Frame& f, Ack& out) {
  if (!is(f, SimFrame::Ack, 6)) return false;
  out.lift_um = static_cast<int32_t>(get(f, 0, 4));
  out.sequence = static_cast<uint16_t>(get(f, 4, 2));
  return true;
}
bool decode_fault(const can::Frame& f, uint8_t& index) {
  if (!is(f, SimFrame::Fault, 1)) return false;
  index = f.data[0];
  return true;
}
bool decode(const can::Frame& f, Body& out) {
  if (!is(f, SimFrame::Body, 8)) return false;
  out.mass_g = static_cast<uint32_t>(get(f, 0, 4));
  out.standing_pelvis_um = static_cast<int32_t>(get(f, 4, 4));
  return true;
}
bool decode_seed(const can::Frame& f, uint64_t& seed) {
  if (!is(f, SimFrame::Seed, 8)) return false;
  seed = get(f, 0, 8);
  return true;
}
bool decode(const can::Frame& f, Start& out) {
  if (!is(f, SimFrame::Start, 8)) return false;
  out.initial_lift_um = static_cast<int32_t>(get(f, 0, 4));
  out.token = static_cast<uint32_t>(get(f, 4, 4));
  return true;
}
bool decode(const can::Frame& f, Ready& out) {
  if (!is(f, SimFrame::Ready, 5)) return false;
  out.token = static_cast<uint32_t>(get(f, 0, 4));
  out.faults = f.data[4];
  return true;
}
bool decode_end(const can::Frame& f, uint32_t& token) {
  if (!is(f, SimFrame::End, 4)) return false;
  token = static_cast<uint32_t>(get(f, 0, 4));
  return true;
}

int32_t to_um(double metres) { return saturate(metres * 1e6); }
int32_t to_mn(double newtons) { return saturate(newtons * 1e3); }

int64_t unwrap_us(uint32_t wire, int64_t previous_us) {
  const auto delta = static_cast<int32_t>(wire - static_cast<uint32_t>(previous_us));
  return previous_us + delta;
}

}  // namespace bws::simcan
