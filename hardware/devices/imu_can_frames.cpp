#include "hardware/devices/imu_can_frames.hpp"

#include <cmath>

namespace bws::devices {

namespace {
int16_t to_q14(double v) {
  const double s = std::nearbyint(v * kImuQuatScale);
  if (s > 32767.0) return 32767;
  if (s < -32768.0) return -32768;
  return static_cast<int16_t>(s);
}
void put16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
uint16_t get16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
}  // namespace

uint16_t crc16_ccitt_false(const uint8_t* data, int len) {
  uint16_t crc = 0xFFFF;
  for (int i = 0; i < len; ++i) {
    crc = static_cast<uint16_t>(crc ^ (uint16_t{data[i]} << 8));
    for (int b = 0; b < 8; ++b)
      crc = static_cast<uint16_t>((crc & 0x8000) ? (crc << 1) ^ 0x1021 : (crc << 1));
  }
  return crc;
}

ImuFramePair encode_imu_sample(uint8_t node, const Eigen::Quaterniond& q, uint32_t device_time_us,
                               uint8_t sequence) {
  ImuFramePair p;
  const bool finite = std::isfinite(q.w()) && std::isfinite(q.x()) && std::isfinite(q.y()) && std::isfinite(q.z());
  p.orientation.id = imu_orientation_cob_id(node);
  p.orientation.len = 8;
  if (finite) {
    const double c[4] = {q.w(), q.x(), q.y(), q.z()};
    for (int i = 0; i < 4; ++i) put16(p.orientation.data + 2 * i, static_cast<uint16_t>(to_q14(c[i])));
  }
  p.timing.id = imu_timing_cob_id(node);
  p.timing.len = 8;
  for (int i = 0; i < 4; ++i) p.timing.data[i] = static_cast<uint8_t>(device_time_us >> (8 * i));
  p.timing.data[4] = sequence;
  p.timing.data[5] = finite ? 0 : kImuStatusNoOrientation;
  put16(p.timing.data + 6, crc16_ccitt_false(p.orientation.data, 8));
  return p;
}

ImuDecode ImuPairDecoder::on_frame(const can::Frame& f, ImuWireSample& out) {
  if (f.flags & (can::Frame::kExtended | can::Frame::kRemote | can::Frame::kError)) return ImuDecode::NotImu;
  if (f.id == imu_orientation_cob_id(node_)) {
    if (f.len != 8) return ImuDecode::WrongLength;
    for (int i = 0; i < 8; ++i) orientation_[i] = f.data[i];
    have_orientation_ = true;  // a second one without timing replaces the first: that sample is lost
    return ImuDecode::Pending;
  }
  if (f.id != imu_timing_cob_id(node_)) return ImuDecode::NotImu;
  if (f.len != 8) return ImuDecode::WrongLength;
  if (!have_orientation_ || get16(f.data + 6) != crc16_ccitt_false(orientation_, 8)) {
    have_orientation_ = false;
    return ImuDecode::Unpaired;
  }
  have_orientation_ = false;
  const auto c = [&](int i) { return static_cast<int16_t>(get16(orientation_ + 2 * i)) / kImuQuatScale; };
  out.q = Eigen::Quaterniond(c(0), c(1), c(2), c(3));
  out.device_time_us = uint32_t(f.data[0]) | (uint32_t(f.data[1]) << 8) | (uint32_t(f.data[2]) << 16) |
                       (uint32_t(f.data[3]) << 24);
  out.sequence = f.data[4];
  out.status = f.data[5];
  return ImuDecode::Sample;
}

}  // namespace bws::devices
