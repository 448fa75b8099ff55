// Reference gait events from markers (Zeni et al. 2008) on synthetic marker
// paths with known extremum times, the gaittoolbox marker reader on a small
// file, and the errors for frames the method cannot use.
#include "kinematics/marker_events.hpp"
#include "kinematics/readers.hpp"
#include "test_util.hpp"

#include "core/rotation.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace bws::kinematics {
namespace {

using test::expect_error;

constexpr double kStride = 1.1;
constexpr double kHs[2] = {0.13, 0.68};  // heel strike phase per side (s into each stride)
constexpr double kTo[2] = {0.83, 0.28};  // toe-off

// The pelvis walks at 1 m/s along `heading` (or around a circle of radius
// `turn_radius_m` if > 0); each foot swings +-0.3 m about it along the
// walking direction, the heel furthest forward at kHs and the toe furthest
// back at kTo.
std::vector<MarkerFrame> walk(double heading, double duration_s, double turn_radius_m = 0) {
  std::vector<MarkerFrame> out;
  for (long i = 0; i * 0.01 <= duration_s; ++i) {
    MarkerFrame f;
    f.t_s = 5.0 + i * 0.01;
    const double t = i * 0.01;
    double h = heading;
    if (turn_radius_m > 0) {
      h = heading + t / turn_radius_m;
      f.pelvis = Eigen::Vector3d(turn_radius_m * std::sin(h), -turn_radius_m * std::cos(h), 0.95);
    } else {
      f.pelvis = Eigen::Vector3d(t * std::cos(h), t * std::sin(h), 0.95);
    }
    const Eigen::Vector3d fwd(std::cos(h), std::sin(h), 0);
    for (Side side : kSides) {
      const int k = index(side);
      f.heel[k] = f.pelvis + 0.3 * std::cos(2 * kPi * (t - kHs[k]) / kStride) * fwd - Eigen::Vector3d(0, 0, 0.85);
      f.toe[k] = f.pelvis - 0.3 * std::cos(2 * kPi * (t - kTo[k]) / kStride) * fwd - Eigen::Vector3d(0, 0, 0.9);
    }
    out.push_back(f);
  }
  return out;
}

TEST(MarkerEvents, FindsEachHeelStrikeAndToeOffAtTheFootsForwardAndBackwardExtremes) {
  const std::vector<MarkerEvent> ev = zeni_events(walk(rad(30.0), 12.0));
  int n = 0;
  for (const MarkerEvent& e : ev) {
    const int k = index(e.side);
    const double phase = e.kind == EventKind::HeelStrike ? kHs[k] : kTo[k];
    const double cycles = (e.t_s - 5.0 - phase) / kStride;
    // A cosine sampled at 100 Hz, refined by a parabola: well under 1 ms.
    EXPECT_NEAR(cycles, std::round(cycles), 0.001 / kStride) << event_name(e.kind) << " at " << e.t_s;
    EXPECT_TRUE(e.straight);
    ++n;
  }
  // 12 s hold 10-11 strides; extremes within the half window of either end are not claimed.
  EXPECT_GE(n, 4 * 10);
  EXPECT_LE(n, 4 * 11);
  for (size_t i = 1; i < ev.size(); ++i) EXPECT_LE(ev[i - 1].t_s, ev[i].t_s);
}

TEST(MarkerEvents, MarksEventsInATightTurnAsNotStraightWalking) {
  // 1 m/s on a 1 m radius: 57 deg/s, above the 30 deg/s limit.
  const std::vector<MarkerEvent> ev = zeni_events(walk(0.0, 8.0, 1.0));
  ASSERT_FALSE(ev.empty());
  for (const MarkerEvent& e : ev) EXPECT_FALSE(e.straight) << e.t_s;
  // A wide turn (5 m radius, 11 deg/s) still counts as straight.
  for (const MarkerEvent& e : zeni_events(walk(0.0, 8.0, 5.0))) EXPECT_TRUE(e.straight) << e.t_s;
}

TEST(MarkerEvents, RefusesTooFewFramesAndAnUnevenFrameRate) {
  std::vector<MarkerFrame> two(2);
  two[1].t_s = 0.01;
  expect_error([&] { zeni_events(two); }, {"marker events", "at least 3 frames, got 2"});
  expect_error([&] { zeni_events(walk(0.0, 0.3)); }, {"31 frames are too few", "direction window"});
  std::vector<MarkerFrame> f = walk(0.0, 4.0);
  f.erase(f.begin() + 200);  // one frame lost: a 20 ms step at t = 7.00 s
  expect_error([&] { zeni_events(f); }, {"frame 200 at t = 7.01", "uniform frame rate"});
}

// A gaittoolbox vicon/ file with the marker columns (and one quaternion, as the real file has).
std::string write_vicon(const std::string& name, const std::string& header, const std::vector<std::string>& rows) {
  const std::string dir = test::temp_path(name);
  std::filesystem::create_directories(dir + "/vicon");
  std::ofstream f(dir + "/vicon/S02-Trial-Walk-1.csv");
  f << "// fs=100  nSamples=" << rows.size() << "\n// frame=world\n" << header << "\n";
  for (const auto& r : rows) f << r << "\n";
  return dir;
}

const std::string kMarkerHeader =
    "PELV_1,PELV_2,PELV_3,LTIO_1,LTIO_2,LTIO_3,LTOE_1,LTOE_2,LTOE_3,RTIO_1,RTIO_2,RTIO_3,RTOE_1,RTOE_2,RTOE_3,qRPV_1";

TEST(Readers, GaittoolboxMarkersNamePelvisAnklesAndToes) {
  const std::string dir = write_vicon("gtb_markers", kMarkerHeader,
                                      {"0,1,0.95,-0.1,1.1,0.1,-0.1,1.2,0.02,0.1,0.9,0.1,0.1,1.0,0.02,1",
                                       "0.01,1.01,0.95,-0.1,1.1,0.1,-0.1,1.2,0.02,0.1,0.92,0.1,0.1,1.02,0.02,1"});
  const std::vector<MarkerFrame> m = read_gaittoolbox_markers(find_gaittoolbox_trial(dir));
  ASSERT_EQ(m.size(), 2u);
  EXPECT_DOUBLE_EQ(m[1].t_s, 0.01);
  EXPECT_DOUBLE_EQ(m[1].pelvis.y(), 1.01);
  EXPECT_DOUBLE_EQ(m[1].heel[index(Side::Right)].y(), 0.92);  // RTIO
  EXPECT_DOUBLE_EQ(m[0].heel[index(Side::Left)].y(), 1.1);    // LTIO
  EXPECT_DOUBLE_EQ(m[1].toe[index(Side::Right)].y(), 1.02);   // RTOE
  EXPECT_DOUBLE_EQ(m[0].toe[index(Side::Left)].z(), 0.02);    // LTOE
}

TEST(Readers, GaittoolboxMarkersRefuseMissingColumnsAndBadCells) {
  std::string no_toe = kMarkerHeader;
  no_toe.replace(no_toe.find("RTOE_2"), 6, "RTOX_2");
  const std::string a = write_vicon("gtb_markers_col", no_toe, {"0,1,0.95,0,0,0,0,0,0,0,0,0,0,0,0,1"});
  expect_error([&] { read_gaittoolbox_markers(find_gaittoolbox_trial(a)); }, {"S02-Trial-Walk-1.csv:3", "missing column 'RTOE_2'"});
  const std::string b = write_vicon("gtb_markers_nan", kMarkerHeader,
                                    {"0,1,0.95,0,0,0,0,0,0,0,0,0,0,0,0,1", "0,1,0.95,0,0,0,0,0,0,0,nan,0,0,0,0,1"});
  expect_error([&] { read_gaittoolbox_markers(find_gaittoolbox_trial(b)); }, {"S02-Trial-Walk-1.csv:5", "RTIO_2", "not finite"});
  const std::string c = write_vicon("gtb_markers_short", kMarkerHeader, {"0,1,0.95,0,0,0"});
  expect_error([&] { read_gaittoolbox_markers(find_gaittoolbox_trial(c)); }, {"S02-Trial-Walk-1.csv:4", "truncated row"});
}

}  // namespace
}  // namespace bws::kinematics
