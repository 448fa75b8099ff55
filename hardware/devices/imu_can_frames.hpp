#pragma once
// IMU-over-CAN frame layout (docs/imu-can.md), bit-exact. One CANopen node
// per sensor, node id = first IMU node + segment index (CanConfig::
// imu_first_node, default 16: pelvis 16, thigh_r 17, shank_r 18, thigh_l 19,
// shank_l 20). Each sample is two frames, sent in this order:
//
//   ORIENTATION  COB-ID 0x180 + node (TPDO1), DLC 8
//     bytes 0-1 w, 2-3 x, 4-5 y, 6-7 z: int16 little-endian, q * 2^14
//     (1 LSB = 6.1e-5; range +-2, so a unit quaternion never saturates)
//   TIMING       COB-ID 0x280 + node (TPDO2), DLC 8
//     bytes 0-3  device time of the sample [us], uint32 LE (wraps after 71.6 min)
//     byte  4    sequence counter, +1 per sample, wraps 255 -> 0
//     byte  5    status: bit 0 = the sensor had no valid orientation (NaN);
//                bits 1-7 reserved, 0
//     bytes 6-7  CRC-16/CCITT-FALSE of the ORIENTATION frame's 8 data bytes,
//                uint16 LE: binds the pair, so a lost frame never pairs one
//                sample's time with another sample's orientation.
//
// Encoding and decoding are pure and allocation-free.

#include "hardware/can/bus.hpp"

#include <Eigen/Geometry>
#include <cstdint>

namespace bws::devices {

inline constexpr double kImuQuatScale = 16384.0;  // 2^14 LSB per unit
inline constexpr uint8_t kImuStatusNoOrientation = 0x01;

inline constexpr uint32_t imu_orientation_cob_id(uint8_t node) { return 0x180u + node; }
inline constexpr uint32_t imu_timing_cob_id(uint8_t node) { return 0x280u + node; }

uint16_t crc16_ccitt_false(const uint8_t* data, int len);

struct ImuFramePair {
  can::Frame orientation;
  can::Frame timing;
};

// A NaN / infinite component sets kImuStatusNoOrientation and sends zeros.
ImuFramePair encode_imu_sample(uint8_t node, const Eigen::Quaterniond& q_ws, uint32_t device_time_us,
                               uint8_t sequence);

// Raw content of a decoded pair (no norm check here: the receiver flags).
struct ImuWireSample {
  Eigen::Quaterniond q{1, 0, 0, 0};   // as sent, not normalised
  uint32_t device_time_us = 0;
  uint8_t sequence = 0;
  uint8_t status = 0;
};

enum class ImuDecode : uint8_t {
  Sample,          // a complete pair: out is filled
  Pending,         // an orientation frame, waiting for its timing frame
  WrongLength,     // DLC is not 8: counted, ignored
  Unpaired,        // timing frame whose CRC matches no pending orientation (a frame was lost)
  NotImu,          // not this node's frame
};

// Pairs the two frames of one node. Feed it every frame of that node in order.
class ImuPairDecoder {
 public:
  explicit ImuPairDecoder(uint8_t node) : node_(node) {}
  ImuDecode on_frame(const can::Frame& f, ImuWireSample& out);
  uint8_t node() const { return node_; }

 private:
  uint8_t node_;
  bool have_orientation_ = false;
  uint8_t orientation_[8] = {};
};

}  // namespace bws::devices
