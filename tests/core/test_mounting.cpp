#include "core/error.hpp"
#include "core/mounting.hpp"

#include <gtest/gtest.h>

using namespace bws;

TEST(Mounting, ParsesAxesIntoSensorFromSegmentRotation) {
  const SensorMounting m = parse_mounting("+z,-y,+x");
  // Sensor x lies along the segment's up axis: R_SB maps segment z to sensor x.
  const Eigen::Vector3d seg_up_in_sensor = m.q_sb * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(seg_up_in_sensor.x(), 1.0, 1e-12);
  EXPECT_EQ(format_mounting(m), "+z,-y,+x");
}

TEST(Mounting, PaperDefaultHasOppositeThighZAxes) {
  const MountingConfig c = MountingConfig::paper_default();
  // Sensor z expressed in the segment frame.
  const Eigen::Vector3d zr = c.sensor[index(Segment::ThighR)].q_sb.inverse() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d zl = c.sensor[index(Segment::ThighL)].q_sb.inverse() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(zr.dot(zl), -1.0, 1e-12);
}

TEST(Mounting, RejectsMalformedAxesNamingTheText) {
  auto message = [](const std::string& s) {
    try {
      parse_mounting(s);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("+x,+x,+z"), "mounting '+x,+x,+z': axes repeat");
  EXPECT_EQ(message("+x,+y,-z"), "mounting '+x,+y,-z': axes form a left-handed frame");
  EXPECT_EQ(message("+x,+y"), "mounting '+x,+y': expected three axes such as +z,-y,+x");
  EXPECT_EQ(message("+x,+y,+w"), "mounting '+x,+y,+w': axis '+w' is not x, y or z");
  EXPECT_EQ(message("x,+y,+z"), "mounting 'x,+y,+z': 'x' is not a signed axis like +x or -z");
}
