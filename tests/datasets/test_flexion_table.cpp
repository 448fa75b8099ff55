// read_flexion: one side's hip and knee flexion from every angle file the
// estimation commands take (bws estimate's CSV, a bws kinematics CSV, OpenSim
// .mot/.sto in OpenSim 4 and SIMM layouts, degrees or radians, either knee
// sign), checked to give the same series; and the refusals, by their text.
#include "core/error.hpp"
#include "core/rotation.hpp"
#include "datasets/flexion_table.hpp"

#include "error_text.hpp"
#include "flexion_walk.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace bws::datasets {
namespace {

using test::message;

constexpr int kRows = 600;  // 6 s at 100 Hz
using test::hip_at;
using test::knee_at;

std::string path_of(const std::string& name) { return ::testing::TempDir() + "bws_flexion_" + name; }

// Writes a header, then kRows rows made by row(i).
std::string write(const std::string& name, const std::string& header, const std::function<std::string(int)>& row) {
  const std::string p = path_of(name);
  std::ofstream f(p);
  f << header;
  for (int i = 0; i < kRows; ++i) f << row(i);
  return p;
}

std::string cells(const char* fmt, double a, double b, double c) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

const char* kOpenSim4 =
    "Coordinates\nversion=1\nnRows=600\nnColumns=5\ninDegrees=%s\n\n"
    "Units are S.I. units (second, meters, Newtons, ...)\n"
    "If the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees "
    "(yes) or radians (no).\n\nendheader\ntime\thip_flexion_r\tknee_angle_r\thip_flexion_l\tknee_angle_l\n";

std::string opensim4(const std::string& name, bool degrees) {
  char header[600];
  std::snprintf(header, sizeof header, kOpenSim4, degrees ? "yes" : "no");
  const double u = degrees ? 1.0 : 1.0 / kDegPerRad;
  return write(name, header, [u](int i) {
    return cells("      %.8f\t     %.12f\t     %.12f", i * 0.01, hip_at(i) * u, knee_at(i) * u) + "\t0\t0\n";
  });
}

void expect_walk(const FlexionSeries& f, double tolerance_deg) {
  ASSERT_EQ(f.t_s.size(), static_cast<size_t>(kRows));
  for (int i = 0; i < kRows; ++i) {
    ASSERT_NEAR(f.t_s[i], i * 0.01, 1e-9) << f.path << " row " << i;
    ASSERT_NEAR(f.hip_deg[i], hip_at(i), tolerance_deg) << f.path << " row " << i;
    ASSERT_NEAR(f.knee_deg[i], knee_at(i), tolerance_deg) << f.path << " row " << i;
  }
}

TEST(FlexionTable, EveryAngleFileFormGivesTheSameSeries) {
  const FlexionSeries own = read_flexion(write("own.csv", "time_s,hip_flexion_deg,knee_flexion_deg\n", [](int i) {
                                           return cells("%.2f,%.12f,%.12f\n", i * 0.01, hip_at(i), knee_at(i));
                                         }),
                                         Side::Right);
  expect_walk(own, 1e-9);
  EXPECT_EQ(own.hip_column, "hip_flexion_deg");
  EXPECT_TRUE(own.notes.empty());

  const FlexionSeries kin =
      read_flexion(write("kin.csv", "time_s,hip_flexion_r_deg,knee_flexion_r_deg,hip_flexion_l_deg,knee_flexion_l_deg\n",
                         [](int i) { return cells("%.2f,0,0,%.12f,%.12f\n", i * 0.01, hip_at(i), knee_at(i)); }),
                   Side::Left);
  expect_walk(kin, 1e-9);
  EXPECT_EQ(kin.knee_column, "knee_flexion_l_deg");

  // The kinematics output saved from a spreadsheet: with German, French, ...
  // settings its "CSV" separates cells by semicolons and writes decimal
  // commas; as tab-delimited text, tabs and decimal points.
  auto with_decimal_commas = [](std::string row) {
    for (char& c : row) c = c == ',' ? ';' : c == '.' ? ',' : c;
    return row;
  };
  const FlexionSeries sheet = read_flexion(
      write("sheet.csv", "time_s;hip_flexion_r_deg;knee_flexion_r_deg;hip_flexion_l_deg;knee_flexion_l_deg\n",
            [&](int i) { return with_decimal_commas(cells("%.2f,0,0,%.12f,%.12f\n", i * 0.01, hip_at(i), knee_at(i))); }),
      Side::Left);
  expect_walk(sheet, 1e-9);
  const FlexionSeries tabs = read_flexion(
      write("tabs.txt", "time_s\thip_flexion_deg\tknee_flexion_deg\n",
            [](int i) { return cells("%.2f\t%.12f\t%.12f\n", i * 0.01, hip_at(i), knee_at(i)); }),
      Side::Right);
  expect_walk(tabs, 1e-9);

  // Saved as Excel's "CSV UTF-8": a byte-order mark before the header (it
  // read as a missing column 'time_s'). Likewise before an OpenSim header.
  const FlexionSeries bom = read_flexion(
      write("bom.csv", "\xEF\xBB\xBFtime_s;hip_flexion_r_deg;knee_flexion_r_deg;hip_flexion_l_deg;knee_flexion_l_deg\n",
            [&](int i) { return with_decimal_commas(cells("%.2f,0,0,%.12f,%.12f\n", i * 0.01, hip_at(i), knee_at(i))); }),
      Side::Left);
  expect_walk(bom, 1e-9);
  EXPECT_EQ(bom.time_column, "time_s");
  char bom_header[600] = "\xEF\xBB\xBF";
  std::snprintf(bom_header + 3, sizeof bom_header - 3, kOpenSim4, "yes");
  expect_walk(read_flexion(write("bom.mot", bom_header,
                                 [](int i) {
                                   return cells("%.8f\t%.12f\t%.12f", i * 0.01, hip_at(i), knee_at(i)) + "\t0\t0\n";
                                 }),
                           Side::Right),
              1e-9);

  // Saved as "Unicode Text" (UTF-16): refused as such, not as missing columns.
  const std::string u16 = path_of("u16.txt");
  std::ofstream(u16, std::ios::binary) << std::string("\xFF\xFEt\0i\0m\0e\0_\0s\0\t\0", 16);
  EXPECT_EQ(message([&] { read_flexion(u16, Side::Right); }),
            u16 + ":1: is UTF-16 text (it begins with the byte-order mark FF FE): save it as UTF-8 text");
  const std::string u16_bare = path_of("u16_bare.txt");
  std::ofstream(u16_bare, std::ios::binary) << std::string("t\0i\0m\0e\0\n\0", 10);
  EXPECT_EQ(message([&] { read_flexion(u16_bare, Side::Right); }),
            u16_bare + ":1: has NUL bytes in its first line (UTF-16 text?): save it as UTF-8 text");

  const FlexionSeries deg = read_flexion(opensim4("deg.mot", true), Side::Right);
  expect_walk(deg, 1e-9);
  EXPECT_EQ(deg.time_column, "time");
  EXPECT_EQ(deg.knee_column, "knee_angle_r");
  EXPECT_TRUE(deg.notes.empty());
  const FlexionSeries rad = read_flexion(opensim4("rad.sto", false), Side::Right);
  expect_walk(rad, 1e-9);
  EXPECT_TRUE(rad.notes.empty());

  // The SIMM layout of OpenSim's own gait2392 examples: no inDegrees line,
  // cells between blanks, a column named twice (two force plates), and the
  // knee flexion negative.
  const std::string simm = write("simm.mot",
                                 "first trial\nnRows=600\nnColumns=5\n\n# SIMM Motion File Header:\nname first trial\n"
                                 "datacolumns 5\ndatarows 600\notherdata 1\nrange 0 6\nendheader\n"
                                 "time   hip_flexion_r   knee_angle_r   ground_force_vx   ground_force_vx\n",
                                 [](int i) {
                                   return cells("  %.5f   %.10f   %.10f", i * 0.01, hip_at(i), -knee_at(i)) + "  0  0\n";
                                 });
  const FlexionSeries s = read_flexion(simm, Side::Right);
  expect_walk(s, 1e-9);
  ASSERT_EQ(s.notes.size(), 2u);
  EXPECT_EQ(s.notes[0], simm + ": no inDegrees line; hip_flexion_r and knee_angle_r reach 62, so they are read as "
                               "degrees (radians stay within 3.14)");
  EXPECT_EQ(s.notes[1], simm + ": knee_angle_r lies within -61.6..-2.4 deg (5th-95th percentile): flexion negative, "
                               "as in OpenSim's gait2392 family of models; negated to flexion positive");
  // The same without inDegrees, in radians.
  const std::string simm_rad =
      write("simm_rad.mot", "endheader\ntime hip_flexion_r knee_angle_r\n", [](int i) {
        return cells("%.5f %.14f %.14f\n", i * 0.01, hip_at(i) / kDegPerRad, knee_at(i) / kDegPerRad);
      });
  const FlexionSeries sr = read_flexion(simm_rad, Side::Right);
  expect_walk(sr, 1e-9);
  ASSERT_EQ(sr.notes.size(), 1u);
  EXPECT_NE(sr.notes[0].find("reach 1.08, so they are read as radians"), std::string::npos) << sr.notes[0];
}

// A file cut off inside its last row (a crash while writing, an interrupted
// copy): the rows before it are read, and a note names the line. A short row
// that ends with a newline is damage inside the file and stays an error.
TEST(FlexionTable, AFileCutOffInsideItsLastRowKeepsTheRowsBeforeIt) {
  for (const bool opensim : {false, true}) {
    const std::string name = opensim ? "cut.mot" : "cut.csv";
    std::string text = opensim ? "inDegrees=yes\nendheader\ntime\thip_flexion_r\tknee_angle_r\n"
                               : "time_s,hip_flexion_deg,knee_flexion_deg\n";
    for (int i = 0; i < kRows; ++i)
      text += cells(opensim ? "%.2f\t%.12f\t%.12f\n" : "%.2f,%.12f,%.12f\n", i * 0.01, hip_at(i), knee_at(i));
    const std::string p = path_of(name);
    std::ofstream(p) << text << (opensim ? "6.00\t12." : "6.00,12.");
    const FlexionSeries f = read_flexion(p, Side::Right);
    expect_walk(f, 1e-9);
    const long last = opensim ? kRows + 4 : kRows + 2;
    ASSERT_EQ(f.notes.size(), 1u) << name;
    EXPECT_EQ(f.notes[0], p + ":" + std::to_string(last) + ": the file ends inside this row (no newline, fewer cells than the rows "
                                                  "before: cut off?); row left out");
    std::ofstream(p) << text << (opensim ? "6.00\t12.\n" : "6.00,12.\n");
    EXPECT_NE(message([&] { read_flexion(p, Side::Right); }).find(p + ":" + std::to_string(last) + ": row has 2 cells"),
              std::string::npos)
        << name;
    // Cut just after a separator: as many cells as the header, one empty.
    std::ofstream(p) << text << (opensim ? "6.00\t12.5\t" : "6.00,12.5,");
    if (!opensim) {  // (an OpenSim line's trailing tabs are padding, dropped before counting)
      const FlexionSeries after_separator = read_flexion(p, Side::Right);
      expect_walk(after_separator, 1e-9);
      EXPECT_EQ(after_separator.notes.size(), 1u);
    }
    // A complete last row without its newline is a row like the others.
    std::ofstream(p) << text << (opensim ? "6.00\t12\t30" : "6.00,12,30");
    const FlexionSeries whole = read_flexion(p, Side::Right);
    EXPECT_EQ(whole.t_s.size(), static_cast<size_t>(kRows + 1)) << name;
    EXPECT_TRUE(whole.notes.empty()) << name;
  }
}

TEST(FlexionTable, BadOpenSimTablesAreRefusedNamingFileAndLine) {
  auto refused = [](const std::string& name, const std::string& text) {
    const std::string p = path_of(name);
    std::ofstream(p) << text;
    return message([&] { read_flexion(p, Side::Right); });
  };
  const std::string head = "inDegrees=yes\nendheader\n";
  const std::string names = "time\thip_flexion_r\tknee_angle_r\n";
  // Each file's text and the message after "<path>".
  const std::vector<std::pair<std::string, std::pair<std::string, std::string>>> cases = {
      {"missing.mot",
       {head + "time\thip_flexion_r\n0\t1\n0.01\t2\n",
        ":3: an OpenSim table needs columns time, hip_flexion_r and knee_angle_r; missing 'knee_angle_r' "
        "(names: time,hip_flexion_r)"}},
      // IMU orientations are not joint angles: the message says where they go.
      {"quat.sto",
       {"DataType=Quaternion\nendheader\ntime\tpelvis_imu\n0\t1,0,0,0\n",
        ":3: an OpenSim table needs columns time, hip_flexion_r and knee_angle_r; missing 'hip_flexion_r' "
        "(names: time,pelvis_imu); this table holds Quaternion data (IMU orientations go through "
        "`bws kinematics` first)"}},
      {"twice.mot",
       {head + "time\thip_flexion_r\tknee_angle_r\thip_flexion_r\n0\t1\t2\t3\n",
        ":3: column 'hip_flexion_r' appears 2 times"}},
      {"units.mot", {"inDegrees=maybe\nendheader\n" + names + "0\t1\t2\n0.01\t1\t2\n", ": inDegrees=maybe: expected yes or no"}},
      {"short.mot", {head + names + "0\t1\t2\n0.01\t2\n", ":5: row has 2 cells, the names line (line 3) has 3"}},
      {"nan.mot", {head + names + "0\t1\t2\n0.01\t2\tabc\n", ":5: column 'knee_angle_r': 'abc' is not a number"}},
      {"order.mot",
       {head + names + "0\t1\t2\n0.02\t2\t3\n0.01\t2\t3\n", ":6: column 'time' is not increasing (0.020000 then 0.010000)"}},
      {"radians.mot",
       {"inDegrees=no\nendheader\n" + names + "0\t1\t0.5\n0.01\t10\t0.5\n",
        ":5: column 'hip_flexion_r': 10 (572.958 deg) is not a joint angle (outside -180..180 deg)"}},
      {"names.mot", {head + "\n\n", ":4: no line of column names after 'endheader'"}},
      {"rows.mot", {head + names, ":3: column names only, no data rows"}},
      {"one.mot", {head + names + "0\t1\t2\n", ": needs at least two samples"}},
  };
  for (const auto& [name, c] : cases) EXPECT_EQ(refused(name, c.first), path_of(name) + c.second) << name;
  std::string p;
  // A CSV without the columns names every form it could have been.
  p = path_of("other.csv");
  EXPECT_EQ(refused("other.csv", "time_s,hip\n0,1\n0.01,2\n"),
            p + ": needs columns time_s,hip_flexion_deg,knee_flexion_deg (or the `bws kinematics` columns "
                "hip_flexion_r_deg,knee_flexion_r_deg, or an OpenSim .mot with time,hip_flexion_r,knee_angle_r)");
  // A pipe is refused before the format is sniffed (opening it would block).
  p = path_of("fifo.mot");
  std::remove(p.c_str());
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  EXPECT_EQ(message([&] { read_flexion(p, Side::Right); }), p + ": not a regular file (a device or a pipe)");
  std::remove(p.c_str());
}

}  // namespace
}  // namespace bws::datasets
