// Readers on well-formed and malformed files: every bad input names the file
// and line (or sensor) and never yields a silently wrong orientation.
#include "kinematics/kinematics_file.hpp"
#include "kinematics/readers.hpp"
#include "synthetic.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>

namespace bws::kinematics {
namespace {

using test::any_contains;
using test::expect_error;
using test::write_temp;

const std::string kStoHeader =
    "DataRate=100.000000\nDataType=Quaternion\nversion=3\nOpenSimVersion=4.1\nendheader\n"
    "time\ttorso_imu\tpelvis_imu\ttibia_r_imu\tfemur_r_imu\ttibia_l_imu\tfemur_l_imu\tcalcn_r_imu\n";
const std::string kUnit = "1,0,0,0";

std::string sto_row(double t, const std::string& pelvis = kUnit, const std::string& tibia_r = kUnit) {
  // torso, pelvis, tibia_r, femur_r, tibia_l, femur_l, calcn_r
  return std::to_string(t) + "\t" + kUnit + "\t" + pelvis + "\t" + tibia_r + "\t0.7071067811865476,0.7071067811865476,0,0\t" +
         kUnit + "\t" + kUnit + "\t" + kUnit + "\n";
}

TEST(Readers, StoReadsNamedColumnsIgnoringOthers) {
  const std::string p = write_temp("ok.sto", kStoHeader + sto_row(0.00) + sto_row(0.01) + sto_row(0.02));
  const ImuRecording r = read_sto(p);
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_NEAR(r.rate_hz, 100.0, 1e-6);
  EXPECT_EQ(r.line[0], 7);
  // femur_r_imu -> thigh_r: 90 deg about x.
  EXPECT_NEAR(r.frames[1].q_ws[index(Segment::ThighR)].x(), std::sqrt(0.5), 1e-12);
  EXPECT_TRUE(r.frames[2].valid[index(Segment::ShankL)]);
  EXPECT_TRUE(r.warnings.empty());
}

TEST(Readers, StoMissingImuColumn) {
  std::string h = kStoHeader;
  h.replace(h.find("femur_l_imu"), 11, "femur_x_imu");
  const std::string p = write_temp("missing.sto", h + sto_row(0));
  expect_error([&] { read_sto(p); }, {p + ":6: missing column 'femur_l_imu'"});
}

// VCHA follows one leg: a recording of the waist and one leg's thigh and
// shank is read, the other leg's sensors marked not worn (every sample
// invalid). A leg with one of its two sensors, no waist, or no leg is
// refused, naming the column.
TEST(Readers, ARecordingOfOneLegIsReadAndOtherSensorSetsAreRefused) {
  // Columns dropped from kStoHeader's (0 time, 1 torso, 2 pelvis, 3 tibia_r, 4 femur_r, 5 tibia_l, 6 femur_l, 7 calcn_r).
  auto sto_without = [](const std::string& name, const std::vector<int>& dropped) {
    auto keep = [&](const std::string& line) {
      std::vector<std::string> cells;
      size_t at = 0;
      for (size_t tab; (tab = line.find('\t', at)) != std::string::npos; at = tab + 1) cells.push_back(line.substr(at, tab - at));
      cells.push_back(line.substr(at));
      std::string out;
      for (size_t c = 0; c < cells.size(); ++c)
        if (std::find(dropped.begin(), dropped.end(), static_cast<int>(c)) == dropped.end())
          out += (out.empty() ? "" : "\t") + cells[c];
      return out;
    };
    const size_t end = kStoHeader.find("endheader\n") + 10;
    std::string text = kStoHeader.substr(0, end) + keep(kStoHeader.substr(end, kStoHeader.size() - end - 1)) + "\n";
    for (double t : {0.00, 0.01, 0.02}) {
      const std::string row = sto_row(t);
      text += keep(row.substr(0, row.size() - 1)) + "\n";
    }
    return write_temp(name, text);
  };
  const std::string right = sto_without("right.sto", {5, 6});  // tibia_l, femur_l
  const ImuRecording r = read_sto(right);
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_EQ(r.worn, (SensorSet{true, true, true, false, false}));
  for (const ImuFrame& f : r.frames) {
    EXPECT_TRUE(f.valid[index(Segment::Pelvis)] && f.valid[index(Segment::ThighR)] && f.valid[index(Segment::ShankR)]);
    EXPECT_FALSE(f.valid[index(Segment::ThighL)] || f.valid[index(Segment::ShankL)]);
  }
  EXPECT_NEAR(r.frames[1].q_ws[index(Segment::ThighR)].x(), std::sqrt(0.5), 1e-12);
  EXPECT_TRUE(r.warnings.empty()) << ::testing::PrintToString(r.warnings);
  const std::string left_sto = sto_without("left.sto", {3, 4});
  EXPECT_EQ(read_sto(left_sto).worn, (SensorSet{true, false, false, true, true}));
  // A standing recording calibrates the sensors of the walk: it may hold
  // more (five for a one-leg walk), not fewer.
  expect_error([&] { process_recording(r, KinematicsOptions{}, read_sto(left_sto, FramesNeeded::AtLeastOne)); },
               {left_sto + ": the standing recording has no thigh_r sensor, which " + right +
                " holds; calibration needs each sensor's standing pose"});

  const std::string half = sto_without("half.sto", {6});
  expect_error([&] { read_sto(half); },
               {half + ":6: missing column 'femur_l_imu' (column 'tibia_l_imu' is there): a leg needs both its thigh "
                       "and its shank sensor, or neither for a recording of the other leg only"});
  const std::string waistless = sto_without("waistless.sto", {2});
  expect_error([&] { read_sto(waistless); },
               {waistless + ":6: missing column 'pelvis_imu': the waist (pelvis) sensor is needed for the hip angles"});
  const std::string legless = sto_without("legless.sto", {3, 4, 5, 6});
  expect_error([&] { read_sto(legless); },
               {legless + ":6: missing column 'femur_r_imu' and column 'tibia_r_imu' (or column 'femur_l_imu' and "
                          "column 'tibia_l_imu'): no leg's sensors, so no joint angle"});

  // The bws CSV writes the sensors worn and reads them back as worn.
  test::SyntheticGait g;
  g.walk_s = 1.0;
  g.stand_s = 0.5;
  ImuRecording left;
  left.source = "synthetic";
  left.worn = SensorSet{true, false, false, true, true};
  left.frames = g.frames();
  for (ImuFrame& f : left.frames) f.valid[index(Segment::ThighR)] = f.valid[index(Segment::ShankR)] = false;
  const std::string p = test::temp_path("left.csv");
  write_imu_csv(p, left);
  std::ifstream in(p);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "time_s,pelvis_qw,pelvis_qx,pelvis_qy,pelvis_qz,thigh_l_qw,thigh_l_qx,thigh_l_qy,thigh_l_qz,"
                    "shank_l_qw,shank_l_qx,shank_l_qy,shank_l_qz");
  const ImuRecording back = read_imu_file(p);
  EXPECT_EQ(back.worn, left.worn);
  ASSERT_EQ(back.frames.size(), left.frames.size());
  for (size_t i = 0; i < left.frames.size(); ++i)
    for (int k = 0; k < kNumSegments; ++k) {
      EXPECT_EQ(back.frames[i].valid[k], left.frames[i].valid[k]);
      if (left.frames[i].valid[k]) {
        EXPECT_LT(angle_between(back.frames[i].q_ws[k], left.frames[i].q_ws[k]), 1e-12);
      }
    }
}

TEST(Readers, StoNanAndNonUnitQuaternionsAreFlaggedWithLineAndSensor) {
  const std::string p = write_temp("nan.sto", kStoHeader + sto_row(0) + sto_row(0.01, "nan,0,0,0") +
                                                  sto_row(0.02, kUnit, "1.2,0,0,0") + sto_row(0.03));
  const ImuRecording r = read_sto(p);
  ASSERT_EQ(r.frames.size(), 4u);
  EXPECT_FALSE(r.frames[1].valid[index(Segment::Pelvis)]);
  EXPECT_TRUE(r.frames[1].valid[index(Segment::ThighR)]);
  EXPECT_FALSE(r.frames[2].valid[index(Segment::ShankR)]);
  EXPECT_TRUE(any_contains(r.warnings, p + ":8: sensor pelvis: quaternion is not a number; sample flagged"));
  EXPECT_TRUE(any_contains(r.warnings, p + ":9: sensor shank_r: quaternion is not unit (norm 1.2); sample flagged"));
}

TEST(Readers, StoTimeGoingBackwardsNamesTheLine) {
  const std::string p = write_temp("back.sto", kStoHeader + sto_row(0) + sto_row(0.01) + sto_row(0.005));
  expect_error([&] { read_sto(p); }, {p + ":9: time goes backwards"});
}

TEST(Readers, ATimeThatIsNotFiniteNamesTheLine) {
  // NaN passes every ordering test and inf overflowed the dropped-sample
  // count; both were read as data (angles shifted by a calibration window
  // that ended at inf).
  const std::string nan_t = write_temp("nan_t.sto", kStoHeader + sto_row(0) + sto_row(0.01) + "nan" +
                                                        sto_row(0.02).substr(sto_row(0.02).find('\t')));
  expect_error([&] { read_sto(nan_t); }, {nan_t + ":9: time nan is not a finite number of seconds"});
  const std::string inf_t = write_temp("inf_t.sto", kStoHeader + sto_row(0) + sto_row(0.01) + "inf" +
                                                        sto_row(0.02).substr(sto_row(0.02).find('\t')));
  expect_error([&] { read_sto(inf_t); }, {inf_t + ":9: time inf is not a finite number of seconds"});
}

TEST(Readers, DroppedAndDuplicatedSamplesAreReported) {
  const std::string p =
      write_temp("gaps.sto", kStoHeader + sto_row(0) + sto_row(0.01) + sto_row(0.02) + sto_row(0.02) + sto_row(0.05) + sto_row(0.06));
  const ImuRecording r = read_sto(p);
  EXPECT_TRUE(any_contains(r.warnings, p + ":10: duplicated sample at t = 0.02 s; row flagged"));
  EXPECT_FALSE(r.frames[3].valid[0]);
  EXPECT_TRUE(any_contains(r.warnings, p + ":11: 2 dropped sample(s) between t = 0.02 s and 0.05 s"));
}

TEST(Readers, EmptyTruncatedAndHeaderOnlyFiles) {
  const std::string empty = write_temp("empty.sto", "");
  expect_error([&] { read_sto(empty); }, {empty + ": file is empty"});
  const std::string noend = write_temp("noend.sto", "DataRate=100\nversion=3\n");
  expect_error([&] { read_sto(noend); }, {noend + ":2: header has no 'endheader' line"});
  const std::string only = write_temp("only.sto", kStoHeader);
  expect_error([&] { read_sto(only); }, {only + ": no data rows"});
  // A file cut off inside its last row (no newline after it): the rows before
  // it are read, that one is left out with a warning naming its line.
  std::string cut = kStoHeader + sto_row(0) + sto_row(0.01) + sto_row(0.02);
  cut.resize(cut.size() - 40);  // the last row loses its last columns and its newline
  const std::string trunc = write_temp("trunc.sto", cut);
  const ImuRecording r = read_sto(trunc);
  EXPECT_EQ(r.frames.size(), 2u);
  EXPECT_TRUE(any_contains(r.warnings, trunc + ":9: the file ends inside this row (")) << ::testing::PrintToString(r.warnings);
  EXPECT_TRUE(any_contains(r.warnings, "(no newline, fewer cells than the rows before: cut off?); row left out"));
  // The same short row with its newline is damage inside the file: refused.
  const std::string shortrow = write_temp("short.sto", cut + "\n" + sto_row(0.02));
  expect_error([&] { read_sto(shortrow); }, {shortrow + ":9: truncated row: expected 8 columns, got"});
  const std::string bad = write_temp("bad.sto", kStoHeader + sto_row(0, "1,0,x,0") + sto_row(0.01));
  expect_error([&] { read_sto(bad); }, {bad + ":7: pelvis_imu: 'x' is not a number"});
  // One row: too little to compute angles from, enough for a standing pose
  // (OpenSense's placement file), whose rate is then unknown.
  const std::string one = write_temp("one.sto", kStoHeader + sto_row(0.5));
  expect_error([&] { read_sto(one); }, {one + ":7: only one data row; need at least two"});
  const ImuRecording pose = read_imu_file(one, FramesNeeded::AtLeastOne);
  ASSERT_EQ(pose.frames.size(), 1u);
  EXPECT_DOUBLE_EQ(pose.frames[0].t_s, 0.5);
  EXPECT_EQ(pose.rate_hz, 0.0);
  const std::string one_nan = write_temp("one_nan.sto", kStoHeader + sto_row(std::nan("")));
  expect_error([&] { read_sto(one_nan, FramesNeeded::AtLeastOne); }, {one_nan + ":7: "});
}

TEST(Readers, CsvRoundTripAndErrors) {
  test::SyntheticGait g;
  g.walk_s = 1.0;
  g.stand_s = 0.5;
  g.noise_deg = 0.5;
  ImuRecording rec;
  rec.source = "synthetic";
  rec.frames = g.frames();
  rec.frames[7].valid[index(Segment::ShankL)] = false;
  const std::string p = test::temp_path("round.csv");
  write_imu_csv(p, rec);
  const ImuRecording back = read_imu_file(p);
  ASSERT_EQ(back.frames.size(), rec.frames.size());
  for (size_t i = 0; i < rec.frames.size(); ++i) {
    EXPECT_DOUBLE_EQ(back.frames[i].t_s, rec.frames[i].t_s);
    for (int k = 0; k < kNumSegments; ++k) {
      EXPECT_EQ(back.frames[i].valid[k], rec.frames[i].valid[k]);
      if (rec.frames[i].valid[k]) {
        EXPECT_LT(angle_between(back.frames[i].q_ws[k], rec.frames[i].q_ws[k]), 1e-12);
      }
    }
  }
  EXPECT_TRUE(any_contains(back.warnings, p + ":9: sensor shank_l: quaternion is not a number"));
  // The same file saved with a UTF-8 byte-order mark (Excel's "CSV UTF-8")
  // reads the same; so does a .sto with one.
  std::ifstream round(p, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(round)), std::istreambuf_iterator<char>());
  const ImuRecording bom = read_imu_file(write_temp("round_bom.csv", "\xEF\xBB\xBF" + text));
  ASSERT_EQ(bom.frames.size(), back.frames.size());
  for (size_t i = 0; i < bom.frames.size(); ++i) {
    EXPECT_EQ(bom.frames[i].t_s, back.frames[i].t_s);
    EXPECT_EQ(bom.frames[i].q_ws[0].coeffs(), back.frames[i].q_ws[0].coeffs());
  }
  const ImuRecording sto = read_imu_file(write_temp("bom.sto", "\xEF\xBB\xBF" + kStoHeader + sto_row(0.0) + sto_row(0.01)));
  EXPECT_EQ(sto.frames.size(), 2u);
  // UTF-16 ("Unicode") is refused as such; it read as a header without 'endheader'.
  const std::string u16 = write_temp("u16.sto", std::string("\xFE\xFF\0D\0a\0t\0a\0\n", 13));
  expect_error([&] { read_imu_file(u16); },
               {u16 + ":1: is UTF-16 text (it begins with the byte-order mark FE FF): save it as UTF-8 text"});

  const std::string hdr =
      "time_s,pelvis_qw,pelvis_qx,pelvis_qy,pelvis_qz,thigh_r_qw,thigh_r_qx,thigh_r_qy,thigh_r_qz,"
      "shank_r_qw,shank_r_qx,shank_r_qy,shank_r_qz,thigh_l_qw,thigh_l_qx,thigh_l_qy,thigh_l_qz,"
      "shank_l_qw,shank_l_qx,shank_l_qy";  // shank_l_qz missing
  const std::string miss = write_temp("miss.csv", hdr + "\n");
  expect_error([&] { read_imu_csv(miss); }, {miss + ":1: missing column 'shank_l_qz'"});
  const std::string back_t = write_temp(
      "back.csv", hdr + ",shank_l_qz\n0.1" + std::string(20 * 0, ',') + ",1,0,0,0,1,0,0,0,1,0,0,0,1,0,0,0,1,0,0,0\n"
                  "0.05,1,0,0,0,1,0,0,0,1,0,0,0,1,0,0,0,1,0,0,0\n");
  expect_error([&] { read_imu_csv(back_t); }, {back_t + ":3: time goes backwards (0.05 s after 0.1 s)"});
}

}  // namespace
}  // namespace bws::kinematics

namespace bws::kinematics {
namespace {

// A gaittoolbox trial folder: the clip imu/T-9-<sensor>.csv (30 rows) and the
// whole recording rawimu/T-9-000_<id>.txt (40 rows, the clip is rows 5..34),
// with ids that say nothing of which sensor they are. Each raw file's
// quaternion is a distinct rotation about x, so the test can tell which file
// filled which segment; gyro rows are distinct per sensor and row. Packet
// counters start near the 16-bit wrap.
const char* const kIds[7] = {"00B4AAA7", "00B4AAA1", "00B4AAA5", "00B4AAA3", "00B4AAA6", "00B4AAA2", "00B4AAA4"};

double gyro(int sensor, int raw_row, int axis) { return std::sin(0.37 * raw_row + 1.3 * sensor + 0.5 * axis); }

std::string write_gaittoolbox_trial(const std::string& name) {
  const std::string dir = test::temp_path(name);
  std::filesystem::create_directories(dir + "/rawimu");
  std::filesystem::create_directories(dir + "/imu");
  std::filesystem::create_directories(dir + "/vicon");
  std::ofstream(dir + "/vicon/T-9.csv") << "// fs=100\nPELV_1\n0\n";
  char cell[64];
  for (int k = 0; k < kGaittoolboxSensors; ++k) {
    std::ofstream raw(dir + "/rawimu/T-9-000_" + kIds[k] + ".txt");
    raw.precision(17);
    raw << "// Update Rate: 100.0Hz\nPacketCounter,SampleTimeFine,Gyr_X,Gyr_Y,Gyr_Z,Quat_q0,Quat_q1,Quat_q2,Quat_q3\n";
    std::ofstream clip(dir + "/imu/T-9-" + kGaittoolboxSensorNames[k] + ".csv");
    clip << "// fs=100 nSamples=30\nori_1,ori_2,ori_3,ori_4,gyr_1,gyr_2,gyr_3\n";
    const double a = 0.05 * (k + 1);  // half-angle of the rotation about x
    for (int i = 0; i < 40; ++i) {
      std::snprintf(cell, sizeof cell, "%.6f,%.6f,%.6f", gyro(k, i, 0), gyro(k, i, 1), gyro(k, i, 2));
      raw << (65534 + i) % 65536 << ",," << cell << "," << std::cos(a) << "," << std::sin(a) << ",0,0\n";
      if (i >= 5 && i < 35) clip << "1,0,0,0," << cell << "\n";
    }
  }
  return dir;
}

double half_angle_x(const Eigen::Quaterniond& q) { return std::atan2(q.x(), q.w()); }

TEST(Readers, GaittoolboxTrialFindsItsSensorsAndClipByTheirGyroRows) {
  const std::string dir = write_gaittoolbox_trial("gtb_trial");
  const GaittoolboxTrial t = find_gaittoolbox_trial(dir);
  EXPECT_EQ(t.name, "T-9");
  EXPECT_EQ(t.vicon, dir + "/vicon/T-9.csv");
  EXPECT_EQ(t.clip_first_raw_row, 5);
  EXPECT_EQ(t.clip_rows, 30);
  for (int k = 0; k < kGaittoolboxSensors; ++k) {
    EXPECT_EQ(t.raw[k], dir + "/rawimu/T-9-000_" + kIds[k] + ".txt") << kGaittoolboxSensorNames[k];
    EXPECT_EQ(t.clip[k], dir + "/imu/T-9-" + kGaittoolboxSensorNames[k] + ".csv");
  }
  const ImuRecording a = read_gaittoolbox_raw(t);
  const ImuRecording b = read_gaittoolbox_raw(t, GaittoolboxShank::LowLeg2);
  ASSERT_EQ(a.frames.size(), 40u);
  // Counter wraps 65535 -> 0 and the time keeps rising by 10 ms.
  EXPECT_NEAR(a.frames[2].t_s, 0.02, 1e-12);
  // Sensors in kGaittoolboxSensorNames order: Pelvis, R_UpLeg, R_LowLeg, L_UpLeg, L_LowLeg, R_LowLeg2, L_LowLeg2.
  EXPECT_NEAR(half_angle_x(a.frames[0].q_ws[index(Segment::Pelvis)]), 0.05, 1e-9);
  EXPECT_NEAR(half_angle_x(a.frames[0].q_ws[index(Segment::ThighR)]), 0.10, 1e-9);
  EXPECT_NEAR(half_angle_x(a.frames[0].q_ws[index(Segment::ShankR)]), 0.15, 1e-9);
  EXPECT_NEAR(half_angle_x(a.frames[0].q_ws[index(Segment::ThighL)]), 0.20, 1e-9);
  EXPECT_NEAR(half_angle_x(a.frames[0].q_ws[index(Segment::ShankL)]), 0.25, 1e-9);
  EXPECT_NEAR(half_angle_x(b.frames[1].q_ws[index(Segment::ShankR)]), 0.30, 1e-9);
  EXPECT_NEAR(half_angle_x(b.frames[1].q_ws[index(Segment::ShankL)]), 0.35, 1e-9);
  EXPECT_NEAR(half_angle_x(b.frames[1].q_ws[index(Segment::ThighL)]), 0.20, 1e-9);
  EXPECT_EQ(read_gaittoolbox_clip(t).frames.size(), 30u);
}

TEST(Readers, GaittoolboxTrialRefusalsNameWhatIsMissing) {
  const std::string dir = write_gaittoolbox_trial("gtb_missing");
  std::filesystem::remove(dir + "/rawimu/T-9-000_" + std::string(kIds[6]) + ".txt");  // L_LowLeg2's
  const GaittoolboxTrial t = find_gaittoolbox_trial(dir);
  EXPECT_TRUE(t.raw[6].empty());
  EXPECT_NO_THROW(read_gaittoolbox_raw(t));
  expect_error([&] { read_gaittoolbox_raw(t, GaittoolboxShank::LowLeg2); },
               {dir + ": trial T-9 has no raw file (rawimu/) matching the clip of L_LowLeg2"});
  std::filesystem::remove(dir + "/imu/T-9-R_UpLeg.csv");
  expect_error([&] { read_gaittoolbox_clip(find_gaittoolbox_trial(dir)); },
               {dir + ": trial T-9 has no clip file imu/T-9-R_UpLeg.csv"});
  expect_error([&] { find_gaittoolbox_trial(dir, "T-8"); }, {dir + ": no gaittoolbox trial 'T-8' (trials: T-9)"});
  std::ofstream(dir + "/vicon/T-10.csv") << "PELV_1\n0\n";
  expect_error([&] { find_gaittoolbox_trial(dir); }, {dir + ": holds several gaittoolbox trials (T-10, T-9); name one with --trial"});
  EXPECT_EQ(find_gaittoolbox_trial(dir, "T-9").clip_first_raw_row, 5);
  expect_error([&] { find_gaittoolbox_trial(dir + "/none"); }, {dir + "/none: not a folder"});
  // A sensor whose clip starts at another raw row than the others' does not
  // belong to this recording.
  const std::string odd = write_gaittoolbox_trial("gtb_odd");
  {
    std::ofstream clip(odd + "/imu/T-9-L_UpLeg.csv", std::ios::trunc);
    clip << "ori_1,ori_2,ori_3,ori_4,gyr_1,gyr_2,gyr_3\n";
    char cell[64];
    for (int i = 6; i < 36; ++i) {
      std::snprintf(cell, sizeof cell, "%.6f,%.6f,%.6f", gyro(3, i, 0), gyro(3, i, 1), gyro(3, i, 2));
      clip << "1,0,0,0," << cell << "\n";
    }
  }
  expect_error([&] { find_gaittoolbox_trial(odd); },
               {odd + "/imu/T-9-L_UpLeg.csv: starts at raw row 6 of", "the other sensors' clips at row 5"});
}

}  // namespace
}  // namespace bws::kinematics

namespace bws::kinematics {
namespace {

// An Xsens MT Manager export of one sensor: counters as given (16-bit),
// every quaternion the identity.
std::string xsens_file(const std::string& name, const std::vector<long>& counters, const char* rate_line) {
  std::string text = "// Start Time: Unknown\n";
  if (rate_line) text += std::string("// ") + rate_line + "\n";
  text += "PacketCounter\tSampleTimeFine\tQuat_q0\tQuat_q1\tQuat_q2\tQuat_q3\n";
  for (long c : counters) text += std::to_string(c) + "\t\t1\t0\t0\t0\n";
  return test::write_temp(name, text);
}

std::vector<long> packets(long first, int n, long skip = -1) {
  std::vector<long> out;
  for (int i = 0; i < n; ++i) {
    const long c = (first + i) % 65536;
    if (c != skip) out.push_back(c);
  }
  return out;
}

// One damaged PacketCounter that jumps ahead (a changed digit) used to be
// taken as the sensor's time, so every row after it "went back" and was
// skipped: most of a recording lost to one byte. Now that row alone is
// skipped, also when it is the first row; a real gap is kept as a gap.
TEST(SensorFiles, ACounterThatJumpsAheadOfItsNeighboursLosesOnlyItsRow) {
  std::vector<long> damaged = packets(100, 400);
  damaged[50] = 30150;  // "150" with a digit in front
  std::vector<long> first_damaged = packets(100, 400);
  first_damaged[0] = 20100;  // behind the next row by less than half the range: not a wrap
  std::vector<long> gap = packets(100, 400);
  gap.erase(gap.begin() + 200, gap.begin() + 250);  // 50 packets lost for real
  const ImuRecording r = read_sensor_files({xsens_file("jp.txt", damaged, "Update Rate: 100.0Hz"),
                                            xsens_file("jtr.txt", first_damaged, "Update Rate: 100.0Hz"),
                                            xsens_file("jsr.txt", gap, "Update Rate: 100.0Hz"),
                                            xsens_file("jtl.txt", packets(100, 400), "Update Rate: 100.0Hz"),
                                            xsens_file("jsl.txt", packets(100, 400), "Update Rate: 100.0Hz")});
  ASSERT_EQ(r.frames.size(), 399u) << "packets 101 .. 499: the thigh's first row is the damaged one";
  size_t valid_pelvis = 0, valid_shank = 0;
  for (const ImuFrame& f : r.frames) {
    valid_pelvis += f.valid[index(Segment::Pelvis)] ? 1 : 0;
    valid_shank += f.valid[index(Segment::ShankR)] ? 1 : 0;
  }
  EXPECT_EQ(valid_pelvis, 398u) << "one packet (150) missing from the pelvis file, flagged";
  EXPECT_EQ(valid_shank, 349u) << "the real gap of 50 packets flagged";
  const std::string jp = test::temp_path("jp.txt"), jtr = test::temp_path("jtr.txt");
  EXPECT_TRUE(any_contains(r.warnings, jp + ":54: PacketCounter 30150 jumps ahead of the rows around it; row skipped"))
      << ::testing::PrintToString(r.warnings);
  EXPECT_TRUE(any_contains(r.warnings, jtr + ":4: PacketCounter 20100 jumps ahead of the rows after it; row skipped"));
  for (const std::string& w : r.warnings) EXPECT_EQ(w.find("goes back"), std::string::npos) << w;
}

// One file per sensor of a one-leg recording: the other leg's two are left
// out (""), and the files there are are matched by packet as five are.
TEST(SensorFiles, ARecordingOfOneLegLeavesOutTheOtherLegsFiles) {
  const ImuRecording r = read_sensor_files({xsens_file("op.txt", packets(100, 300), "Update Rate: 100.0Hz"), "", "",
                                            xsens_file("otl.txt", packets(102, 300), "Update Rate: 100.0Hz"),
                                            xsens_file("osl.txt", packets(100, 300, 250), "Update Rate: 100.0Hz")});
  EXPECT_EQ(r.worn, (SensorSet{true, false, false, true, true}));
  ASSERT_EQ(r.frames.size(), 298u) << "packets 102 .. 399, the ones the three files cover";
  size_t valid_shank = 0;
  for (const ImuFrame& f : r.frames) {
    EXPECT_FALSE(f.valid[index(Segment::ThighR)] || f.valid[index(Segment::ShankR)]);
    EXPECT_TRUE(f.valid[index(Segment::Pelvis)] && f.valid[index(Segment::ThighL)]);
    valid_shank += f.valid[index(Segment::ShankL)] ? 1 : 0;
  }
  EXPECT_EQ(valid_shank, 297u) << "packet 250 missing from the shank's file";
  EXPECT_TRUE(any_contains(r.warnings, "1 sensor sample(s) missing from their file")) << ::testing::PrintToString(r.warnings);
  const std::string op = test::temp_path("op.txt");
  expect_error([&] { read_sensor_files({op, op, "", op, op}); },
               {op + ": missing the shank_r sensor's file (the thigh_r sensor's file is there): a leg needs both its "
                     "thigh and its shank sensor, or neither for a recording of the other leg only"});
}

// A file cut short limits the frames to the packets all five share; when a
// calibration window then lies beyond them, the error says which file did it.
TEST(SensorFiles, AFileThatEndsEarlyIsNamedWhenTheWindowLiesBeyondTheRecording) {
  const ImuRecording r = read_sensor_files({xsens_file("ep.txt", packets(100, 600), "Update Rate: 100.0Hz"),
                                            xsens_file("etr.txt", packets(100, 600), "Update Rate: 100.0Hz"),
                                            xsens_file("esr.txt", packets(100, 150), "Update Rate: 100.0Hz"),
                                            xsens_file("etl.txt", packets(100, 600), "Update Rate: 100.0Hz"),
                                            xsens_file("esl.txt", packets(100, 600), "Update Rate: 100.0Hz")});
  ASSERT_EQ(r.frames.size(), 150u);
  ASSERT_EQ(r.span_limits.size(), 1u);
  const std::string esr = test::temp_path("esr.txt");
  EXPECT_EQ(r.span_limits[0], esr + ": its samples end 4.50 s before the other files'; the frames end with it");
  KinematicsOptions opt;
  opt.calibration_window = TimeWindow{2.0, 4.0};
  expect_error([&] { process_recording(r, opt); },
               {test::temp_path("ep.txt") + ": calibration window [2.000, 4.000) s lies outside the recording (0.000 .. "
                                            "1.490 s); " + esr + ": its samples end 4.50 s before the other files'"});
}

TEST(SensorFiles, XsensExportsAreMatchedByPacketAcrossTheCounterWrap) {
  // pelvis 65530 .. 3 (wraps), the right thigh joins two packets later, the
  // right shank lost packet 1, the left shank stops at packet 2.
  const std::array<std::string, kNumSegments> files{
      xsens_file("p.txt", packets(65530, 10), "Update Rate: 100.0Hz"),
      xsens_file("tr.txt", packets(65532, 8), "Update Rate: 100.0Hz"),
      xsens_file("sr.txt", packets(65530, 10, 1), "Update Rate: 100.0Hz"),
      xsens_file("tl.txt", packets(65530, 10), "Update Rate: 100.0Hz"),
      xsens_file("sl.txt", packets(65530, 9), "Update Rate: 100.0Hz")};
  const ImuRecording r = read_sensor_files(files);
  ASSERT_EQ(r.frames.size(), 7u) << "packets 65532 .. 2, the ones all five cover";
  EXPECT_DOUBLE_EQ(r.frames[6].t_s, 0.06);
  EXPECT_EQ(r.line[0], 6) << "the pelvis file's line of packet 65532";
  for (size_t i = 0; i < r.frames.size(); ++i)
    EXPECT_EQ(r.frames[i].valid[index(Segment::ShankR)], i != 5) << "packet 1 is frame 5";
  EXPECT_TRUE(any_contains(r.warnings, "1 sensor sample(s) missing from their file (PacketCounter gaps); flagged"));
}

TEST(SensorFiles, TheRateComesFromTheFilesOrIsAskedFor) {
  std::array<std::string, kNumSegments> files;
  for (int k = 0; k < kNumSegments; ++k) files[k] = xsens_file("n" + std::to_string(k) + ".txt", packets(7, 5), nullptr);
  expect_error([&] { read_sensor_files(files); },
               {files[0] + ": sampling rate not given (an Xsens 'Update Rate:' or 'OutputRate:' line, or 'fs='); give --rate HZ"});
  const ImuRecording r = read_sensor_files(files, 60.0);
  ASSERT_EQ(r.frames.size(), 5u);
  EXPECT_DOUBLE_EQ(r.frames[3].t_s, 3.0 / 60.0);
  for (int k = 0; k < kNumSegments; ++k)
    files[k] = xsens_file("h" + std::to_string(k) + ".txt", packets(7, 5), "Update Rate: 100.0Hz");
  files[2] = xsens_file("r2.txt", packets(7, 5), "fs=50");
  expect_error([&] { read_sensor_files(files); },
               {files[2] + ": sampling rate 50 Hz, " + files[0] + " says 100 Hz; give --rate HZ"});
  EXPECT_EQ(read_sensor_files(files, 50.0).frames.size(), 5u) << "a given rate overrides the files'";
}

TEST(SensorFiles, DotExportsWithTimeGoRowForRowAndMustAgree) {
  auto dot = [](const std::string& name, const std::vector<std::string>& times) {
    std::string text = "time_s,Quat_W,Quat_X,Quat_Y,Quat_Z\n";
    for (const auto& t : times) text += t + ",0.7071067811865476,0.7071067811865476,0,0\n";
    return test::write_temp(name, text);
  };
  std::array<std::string, kNumSegments> files;
  for (int k = 0; k < kNumSegments; ++k) files[k] = dot("d" + std::to_string(k) + ".csv", {"0", "0.02", "0.04"});
  const ImuRecording r = read_sensor_files(files);
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_DOUBLE_EQ(r.frames[2].t_s, 0.04);
  EXPECT_NEAR(r.frames[1].q_ws[index(Segment::ThighL)].w(), 0.7071067811865476, 1e-15);
  // Semicolon-separated with decimal commas (an export made with German,
  // French, ... settings, or saved from a spreadsheet so): the same.
  {
    std::string text = "time_s;Quat_W;Quat_X;Quat_Y;Quat_Z\n";
    for (const char* t : {"0", "0,02", "0,04"}) text += std::string(t) + ";0,7071067811865476;0,7071067811865476;0;0\n";
    std::array<std::string, kNumSegments> sheet = files;
    sheet[3] = test::write_temp("semicolons.csv", text);
    const ImuRecording c = read_sensor_files(sheet);
    ASSERT_EQ(c.frames.size(), 3u);
    EXPECT_NEAR(c.frames[1].q_ws[index(Segment::ThighL)].w(), 0.7071067811865476, 1e-15);
    EXPECT_TRUE(c.frames[2].valid[index(Segment::ThighL)]);
  }
  files[3] = dot("late.csv", {"0", "0.03", "0.04"});
  expect_error([&] { read_sensor_files(files); }, {files[3] + ":3: time_s 0.03 is not the pelvis file's 0.02 of the same row"});
  files[3] = dot("short.csv", {"0", "0.02"});
  expect_error([&] { read_sensor_files(files); }, {files[3] + ": has 2 rows, " + files[0] + " has 3"});
  files[3] = xsens_file("mixed.txt", packets(0, 3), "Update Rate: 100.0Hz");
  expect_error([&] { read_sensor_files(files); }, {files[3] + ": tells time differently from " + files[0]});
}

TEST(SensorFiles, BadCountersAndMissingColumnsNameFileAndLine) {
  std::array<std::string, kNumSegments> files;
  for (int k = 0; k < kNumSegments; ++k)
    files[k] = xsens_file("c" + std::to_string(k) + ".txt", packets(100, 5), "Update Rate: 100.0Hz");
  files[1] = xsens_file("dup.txt", {100, 101, 101, 102, 103, 104}, "Update Rate: 100.0Hz");
  const ImuRecording r = read_sensor_files(files);
  EXPECT_EQ(r.frames.size(), 5u);
  EXPECT_TRUE(any_contains(r.warnings, files[1] + ":6: PacketCounter 101 repeats or goes back; row skipped"));
  files[1] = xsens_file("big.txt", {100, 70000}, "Update Rate: 100.0Hz");
  expect_error([&] { read_sensor_files(files); }, {files[1] + ":5: PacketCounter: '70000' is not a 16-bit counter"});
  files[1] = test::write_temp("noq.txt", "PacketCounter,Acc_X\n1,0\n");
  expect_error([&] { read_sensor_files(files); },
               {files[1] + ":1: sensor thigh_r: no orientation columns (a quaternion: Quat_q0..Quat_q3, "
                           "Quat_W..Quat_Z, ori_1..ori_4 or qw,qx,qy,qz; a rotation matrix: Mat[1][1]..Mat[3][3]; "
                           "Euler angles: Roll,Pitch,Yaw or Euler_X..Euler_Z)"});
  files[1] = test::write_temp("empty_rows.txt", "// Update Rate: 100.0Hz\nPacketCounter,Quat_q0,Quat_q1,Quat_q2,Quat_q3\n");
  expect_error([&] { read_sensor_files(files); }, {files[1] + ":2: no data rows"});
  expect_error([&] { read_sensor_files({::testing::TempDir(), files[1], files[2], files[3], files[4]}); },
               {": is a folder, not a recording"});
}

// The same orientations as MT Manager writes them in each of its three
// orientation forms (6 decimals, tab-separated, the empty date and UTC cells
// and zero-padded counters of its exports, as in OpenSim's Xsens test file),
// and in its three world frames.
enum class Form { Quaternion, Matrix, Euler };

std::string xsens_orientation_file(const std::string& name, const std::vector<Eigen::Quaterniond>& q_enu, Form form,
                                   const char* world) {
  // The file's world from ENU: the inverse of the reader's turn.
  Eigen::Matrix3d file_from_enu = Eigen::Matrix3d::Identity();
  if (std::string(world) == "NED") file_from_enu << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  if (std::string(world) == "NWU") file_from_enu << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  std::string text = std::string("// Update Rate: 100.0Hz\n// Coordinate system: ") + world +
                     "\nPacketCounter\tSampleTimeFine\tYear\tUTC_Nano\tAcc_X\tAcc_Y\tAcc_Z";
  if (form == Form::Quaternion) text += "\tQuat_q0\tQuat_q1\tQuat_q2\tQuat_q3";
  // MT Manager's column order: down each column of R.
  if (form == Form::Matrix) text += "\tMat[1][1]\tMat[2][1]\tMat[3][1]\tMat[1][2]\tMat[2][2]\tMat[3][2]\tMat[1][3]\tMat[2][3]\tMat[3][3]";
  if (form == Form::Euler) text += "\tRoll\tPitch\tYaw";
  text += "\n";
  char cell[64];
  auto put = [&](double v) {
    std::snprintf(cell, sizeof cell, "\t%.6f", v);
    text += cell;
  };
  for (size_t i = 0; i < q_enu.size(); ++i) {
    std::snprintf(cell, sizeof cell, "%05zu\t\t\t\t0.1\t0.2\t9.8", 3583 + i);
    text += cell;
    const Eigen::Matrix3d R = file_from_enu * q_enu[i].toRotationMatrix();
    if (form == Form::Quaternion) {
      const Eigen::Quaterniond q(R);
      for (double v : {q.w(), q.x(), q.y(), q.z()}) put(v);
    }
    if (form == Form::Matrix)
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) put(R(r, c));
    if (form == Form::Euler) {
      const EulerZYX e = euler_zyx_from_rotation(R);
      for (double v : {e.x, e.y, e.z}) put(deg(v));
    }
    text += "\n";
  }
  return test::write_temp(name, text);
}

TEST(SensorFiles, MatrixAndEulerExportsInAnyXsensWorldGiveTheSameOrientations) {
  // Seeded orientations of every kind, within the Euler angles' pitch range.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> roll_yaw(-179.0, 179.0), pitch(-85.0, 85.0);
  std::array<std::vector<Eigen::Quaterniond>, kNumSegments> truth;
  for (auto& sensor : truth)
    for (int i = 0; i < 40; ++i) {
      const double r = roll_yaw(rng), p = pitch(rng), y = roll_yaw(rng);
      sensor.emplace_back(rotation_from_euler_zyx({rad(r), rad(p), rad(y)}));
    }
  auto read = [&](Form form, const char* world) {
    std::array<std::string, kNumSegments> files;
    for (int k = 0; k < kNumSegments; ++k)
      files[k] = xsens_orientation_file(std::string("form") + std::to_string(static_cast<int>(form)) + world +
                                            std::to_string(k) + ".txt",
                                        truth[k], form, world);
    return read_sensor_files(files);
  };
  for (const char* world : {"ENU", "NED", "NWU"})
    for (Form form : {Form::Quaternion, Form::Matrix, Form::Euler}) {
      const ImuRecording r = read(form, world);
      ASSERT_EQ(r.frames.size(), 40u);
      EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
      // In the ENU world all three forms are the orientation itself; in the
      // others it is a turn of the world away (the same for every sensor,
      // so relative rotations are unchanged): ENU and NWU share the
      // vertical, and NED's down becomes up.
      for (int k = 0; k < kNumSegments; ++k)
        for (size_t i = 0; i < 40; ++i) {
          ASSERT_TRUE(r.frames[i].valid[k]);
          // 6 printed decimals: 1e-6 per entry, a few 1e-6 rad; Euler
          // degrees to 6 decimals are 2e-8 rad.
          EXPECT_LT(angle_between(r.frames[i].q_ws[k], truth[k][i]), 2e-5)
              << world << " form " << static_cast<int>(form) << " sensor " << k << " row " << i;
        }
    }
}

// Xsens DOT's CSV export starts with a preamble that has no comment prefix
// (as its app writes it, 2021), then the header; its Euler_X..Z are roll,
// pitch and yaw; it names no rate.
TEST(SensorFiles, DotExportsWithTheirPreambleAreRead) {
  auto dot = [](const std::string& name, double yaw_deg, const char* rate_line = "") {
    std::string text =
        std::string("sep=,\nDeviceTag:,bei\nFirmwareVersion:,1.6.0\nAppVersion:,2021.0\n") + rate_line +
        "StartTime: ,2021-08-30_17:05:05_000 GMT+8\n\xc2\xa9 Xsens Technologies B. V. 2005-2021\n\n"
        "PacketCounter,SampleTimeFine,Euler_X,Euler_Y,Euler_Z,Acc_X,Acc_Y,Acc_Z,Gyr_X,Gyr_Y,Gyr_Z\n";
    for (int i = 0; i < 4; ++i)
      text += std::to_string(i) + "," + std::to_string(2974023062L + 8333L * i) + ",-179.98799133300781,"
              "-0.25218504667282," + std::to_string(yaw_deg) + ",0,0,-9.65,0,0,0\n";
    return test::write_temp(name, text);
  };
  std::array<std::string, kNumSegments> files;
  for (int k = 0; k < kNumSegments; ++k) files[k] = dot("dot" + std::to_string(k) + ".csv", -136.0 + 10 * k);
  expect_error([&] { read_sensor_files(files); }, {files[0] + ": sampling rate not given"});
  const ImuRecording r = read_sensor_files(files, 120.0);
  ASSERT_EQ(r.frames.size(), 4u);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_EQ(r.line[0], 9) << "the first data row, after the 7 preamble lines and the header";
  EXPECT_DOUBLE_EQ(r.frames[3].t_s, 3.0 / 120.0);
  EXPECT_LT(angle_between(r.frames[0].q_ws[index(Segment::ThighL)],
                          Eigen::Quaterniond(rotation_from_euler_zyx({rad(-179.98799133300781), rad(-0.25218504667282),
                                                                      rad(-106.0)}))),
            1e-9);
  // Later app versions name the rate in the preamble.
  for (int k = 0; k < kNumSegments; ++k) files[k] = dot("dotr" + std::to_string(k) + ".csv", 0, "OutputRate:,60Hz\n");
  const ImuRecording at60 = read_sensor_files(files);
  EXPECT_DOUBLE_EQ(at60.frames[3].t_s, 3.0 / 60.0);
  files[2] = test::write_temp("noheader.csv", "sep=,\nDeviceTag:,x\nAcc_X,Acc_Y,Acc_Z\n0,0,9.8\n");
  expect_error([&] { read_sensor_files(files, 120.0); },
               {files[2] + ": sensor shank_r: no header line with a time, PacketCounter or orientation column"});
}

TEST(SensorFiles, ABadMatrixOrEulerRowIsFlaggedAndAnUnknownWorldRefused) {
  const std::vector<Eigen::Quaterniond> one(3, Eigen::Quaterniond::Identity());
  std::array<std::string, kNumSegments> files;
  for (int k = 0; k < kNumSegments; ++k)
    files[k] = xsens_orientation_file("m" + std::to_string(k) + ".txt", one, Form::Matrix, "ENU");
  // A scaled matrix, a reflection and a NaN entry.
  files[1] = test::write_temp("badmat.txt",
                              "// Update Rate: 100.0Hz\nPacketCounter\tMat[1][1]\tMat[2][1]\tMat[3][1]\tMat[1][2]\t"
                              "Mat[2][2]\tMat[3][2]\tMat[1][3]\tMat[2][3]\tMat[3][3]\n"
                              "3583\t1.1\t0\t0\t0\t1.1\t0\t0\t0\t1.1\n"
                              "3584\t-1\t0\t0\t0\t1\t0\t0\t0\t1\n"
                              "3585\tNaN\t0\t0\t0\t1\t0\t0\t0\t1\n");
  const ImuRecording r = read_sensor_files(files);
  ASSERT_EQ(r.frames.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(r.frames[i].valid[index(Segment::ThighR)]) << i;
  EXPECT_TRUE(r.frames[0].valid[index(Segment::Pelvis)]);
  EXPECT_TRUE(any_contains(r.warnings, files[1] + ":3: sensor thigh_r: rotation matrix is not a rotation "
                                                    "(max |R^T R - I| 0.21, det 1.33); sample flagged"));
  EXPECT_TRUE(any_contains(r.warnings, files[1] + ":4: sensor thigh_r: rotation matrix is not a rotation "
                                                    "(max |R^T R - I| 0, det -1); sample flagged"));
  EXPECT_TRUE(any_contains(r.warnings, files[1] + ":5: sensor thigh_r: rotation matrix is not a number; sample flagged"));

  files[1] = test::write_temp("badeuler.txt",
                              "// Update Rate: 100.0Hz\nPacketCounter,Euler_X,Euler_Y,Euler_Z\n"
                              "3583,10,20,30\n3584,nan,0,0\n3585,0,0,1e6\n");
  const ImuRecording e = read_sensor_files(files);
  EXPECT_TRUE(e.frames[0].valid[index(Segment::ThighR)]);
  EXPECT_FALSE(e.frames[1].valid[index(Segment::ThighR)]);
  EXPECT_FALSE(e.frames[2].valid[index(Segment::ThighR)]);
  EXPECT_TRUE(any_contains(e.warnings, files[1] + ":4: sensor thigh_r: Euler angles are not numbers; sample flagged"));
  EXPECT_TRUE(any_contains(e.warnings, files[1] + ":5: sensor thigh_r: Euler angles are not angles in degrees "
                                                   "(beyond +-360); sample flagged"));
  // Xsens DOT's Euler_X..Z are roll, pitch, yaw as MT Manager's.
  EXPECT_LT(angle_between(e.frames[0].q_ws[index(Segment::ThighR)],
                          Eigen::Quaterniond(rotation_from_euler_zyx({rad(10), rad(20), rad(30)}))),
            1e-12);

  files[1] = test::write_temp("world.txt",
                              "// Update Rate: 100.0Hz\n\n// Coordinate system: XYZ\nPacketCounter,Roll,Pitch,Yaw\n"
                              "3583,0,0,0\n");
  expect_error([&] { read_sensor_files(files); },
               {files[1] + ":3: coordinate system 'XYZ' is not one of ENU, NED, NWU"});
}

}  // namespace
}  // namespace bws::kinematics
