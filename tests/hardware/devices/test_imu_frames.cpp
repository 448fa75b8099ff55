// IMU-over-CAN frame layout: bit-exact encoding, pairing by CRC, bad frames.
#include "hardware/devices/imu_can_frames.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bws::devices {
namespace {

TEST(ImuCanFrames, CrcIsCcittFalse) {
  const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc16_ccitt_false(check, 9), 0x29B1);  // the standard check value
}

TEST(ImuCanFrames, EncodesTheDocumentedBytes) {
  const ImuFramePair p = encode_imu_sample(17, Eigen::Quaterniond(0.5, -0.5, 0.25, 1.0), 0x01020304u, 200);
  EXPECT_EQ(p.orientation.id, 0x191u);
  EXPECT_EQ(p.timing.id, 0x291u);
  ASSERT_EQ(p.orientation.len, 8);
  const uint8_t q[8] = {0x00, 0x20, 0x00, 0xE0, 0x00, 0x10, 0x00, 0x40};  // 8192, -8192, 4096, 16384
  for (int i = 0; i < 8; ++i) EXPECT_EQ(p.orientation.data[i], q[i]) << i;
  const uint8_t t[6] = {0x04, 0x03, 0x02, 0x01, 200, 0x00};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(p.timing.data[i], t[i]) << i;
  const uint16_t crc = crc16_ccitt_false(q, 8);
  EXPECT_EQ(p.timing.data[6], crc & 0xFF);
  EXPECT_EQ(p.timing.data[7], crc >> 8);
}

TEST(ImuCanFrames, RoundTripsWithinQuantisation) {
  ImuPairDecoder dec(16);
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const ImuFramePair p = encode_imu_sample(16, q, 123456789u, 7);
  ImuWireSample s;
  EXPECT_EQ(dec.on_frame(p.orientation, s), ImuDecode::Pending);
  ASSERT_EQ(dec.on_frame(p.timing, s), ImuDecode::Sample);
  EXPECT_EQ(s.device_time_us, 123456789u);
  EXPECT_EQ(s.sequence, 7);
  EXPECT_EQ(s.status, 0);
  EXPECT_NEAR(s.q.w(), q.w(), 0.5 / kImuQuatScale);
  EXPECT_NEAR(s.q.x(), q.x(), 0.5 / kImuQuatScale);
  EXPECT_NEAR(s.q.y(), q.y(), 0.5 / kImuQuatScale);
  EXPECT_NEAR(s.q.z(), q.z(), 0.5 / kImuQuatScale);
}

TEST(ImuCanFrames, NanQuaternionIsFlaggedAtTheSource) {
  ImuPairDecoder dec(16);
  const ImuFramePair p = encode_imu_sample(16, Eigen::Quaterniond(NAN, 0, 0, 0), 1, 0);
  ImuWireSample s;
  dec.on_frame(p.orientation, s);
  ASSERT_EQ(dec.on_frame(p.timing, s), ImuDecode::Sample);
  EXPECT_EQ(s.status & kImuStatusNoOrientation, kImuStatusNoOrientation);
}

TEST(ImuCanFrames, WrongLengthAndLostFramesAreNotPaired) {
  ImuPairDecoder dec(16);
  ImuWireSample s;
  ImuFramePair a = encode_imu_sample(16, Eigen::Quaterniond(1, 0, 0, 0), 1000, 1);
  ImuFramePair b = encode_imu_sample(16, Eigen::Quaterniond(0, 1, 0, 0), 11000, 2);
  can::Frame short_frame = a.orientation;
  short_frame.len = 6;
  EXPECT_EQ(dec.on_frame(short_frame, s), ImuDecode::WrongLength);
  // a's timing frame lost, b's orientation lost: a's orientation must not
  // pair with b's timing.
  EXPECT_EQ(dec.on_frame(a.orientation, s), ImuDecode::Pending);
  EXPECT_EQ(dec.on_frame(b.timing, s), ImuDecode::Unpaired);
  EXPECT_EQ(dec.on_frame(a.timing, s), ImuDecode::Unpaired) << "no orientation pending any more";
  can::Frame other = a.orientation;
  other.id = 0x191;
  EXPECT_EQ(dec.on_frame(other, s), ImuDecode::NotImu);
}

}  // namespace
}  // namespace bws::devices
