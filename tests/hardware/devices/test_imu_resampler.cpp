// Resampling one stream: slerp between bracketing samples, hold only nearby,
// stale (never extrapolated) beyond.
#include "core/rotation.hpp"
#include "hardware/devices/imu_resampler.hpp"

#include <gtest/gtest.h>

namespace bws::devices {
namespace {

Eigen::Quaterniond about_z(double a) { return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())); }

TEST(ImuResampler, SlerpsBetweenBracketingSamples) {
  ImuResampler r(25'000, 5'000);
  r.add(0, about_z(0.0));
  r.add(10'000, about_z(0.4));
  Eigen::Quaterniond q;
  ASSERT_TRUE(r.at(2'500, q));
  EXPECT_NEAR(angle_between(q, about_z(0.1)), 0.0, 1e-12);
  ASSERT_TRUE(r.at(10'000, q));
  EXPECT_NEAR(angle_between(q, about_z(0.4)), 0.0, 1e-12);
}

TEST(ImuResampler, TakesTheShortWayForOppositeSignQuaternions) {
  ImuResampler r(25'000, 5'000);
  r.add(0, about_z(0.2));
  Eigen::Quaterniond neg = about_z(0.4);
  neg.coeffs() *= -1.0;  // the same rotation
  r.add(10'000, neg);
  Eigen::Quaterniond q;
  ASSERT_TRUE(r.at(5'000, q));
  EXPECT_NEAR(angle_between(q, about_z(0.3)), 0.0, 1e-12);
}

TEST(ImuResampler, HoldsOnlyNearbyAndNeverExtrapolatesFar) {
  ImuResampler r(25'000, 5'000);
  r.add(0, about_z(0.0));
  r.add(40'000, about_z(1.0));  // a 40 ms gap: too wide to slerp across
  Eigen::Quaterniond q;
  ASSERT_TRUE(r.at(4'000, q));
  EXPECT_NEAR(angle_between(q, about_z(0.0)), 0.0, 1e-12);
  EXPECT_FALSE(r.at(20'000, q)) << "stale inside the gap";
  ASSERT_TRUE(r.at(36'000, q));
  EXPECT_NEAR(angle_between(q, about_z(1.0)), 0.0, 1e-12);
  EXPECT_TRUE(r.at(45'000, q));
  EXPECT_FALSE(r.at(45'001, q)) << "no extrapolation past the hold time";
}

TEST(ImuResampler, OrdersOutOfOrderSamplesAndDropsTheOldestWhenFull) {
  ImuResampler r(25'000, 5'000);
  for (int k = 0; k < ImuResampler::kCapacity + 5; ++k) r.add(k * 10'000, about_z(0.01 * k));
  r.add(5 * 10'000 + 5'000, about_z(0.055));  // older than most, inside the window
  EXPECT_EQ(r.size(), ImuResampler::kCapacity);
  Eigen::Quaterniond q;
  EXPECT_FALSE(r.at(0, q)) << "oldest dropped";
  ASSERT_TRUE(r.at(300'000, q));
  EXPECT_NEAR(angle_between(q, about_z(0.30)), 0.0, 1e-12);
}

}  // namespace
}  // namespace bws::devices
