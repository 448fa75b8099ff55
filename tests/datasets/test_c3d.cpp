// The C3D reader (datasets/c3d.hpp) against files laid out byte by byte as
// the C3D specification describes them (c3d_writer.hpp): both byte orders,
// both number formats, analog data between the frames, labels continued in
// LABELS2, groups after their parameters; Plug-in Gait angles through
// read_flexion(); damaged files refused by offset or parameter, a cut-off
// data section kept up to its last whole frame, and a seeded sweep of
// damaged files that must each read or throw bws::Error (run under ASan).
#include "core/error.hpp"
#include "core/rotation.hpp"
#include "datasets/c3d.hpp"
#include "datasets/flexion_table.hpp"
#include "datasets/recorded.hpp"
#include "subject/walker.hpp"

#include "c3d_writer.hpp"
#include "error_text.hpp"
#include "flexion_walk.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

namespace bws::datasets {
namespace {

using test::C3dSpec;
using test::message;
using test::write_c3d;

std::string save(const std::string& name, const std::string& bytes) {
  const std::string p = ::testing::TempDir() + "bws_c3d_" + name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

using test::hip_at;
using test::knee_at;

// Plug-in Gait's outputs for one subject: markers in mm, angles in degrees
// (X = flexion), with the Nexus subject prefix.
C3dSpec gait(size_t frames) {
  C3dSpec s;
  s.frames = frames;
  s.labels = {"Pat01:LASI", "Pat01:RASI", "Pat01:LHipAngles", "Pat01:LKneeAngles", "Pat01:RHipAngles", "Pat01:RKneeAngles"};
  s.value = [](size_t f, size_t p) -> std::array<float, 3> {
    if (p < 2) return {p == 0 ? -120.0f : 120.0f, 300.0f + static_cast<float>(f), 950.0f};
    const bool hip = p == 2 || p == 4;
    const double flex = hip ? hip_at(f) : knee_at(f);
    return {static_cast<float>(flex), 2.5f, -4.0f};
  };
  return s;
}

TEST(C3d, BothByteOrdersAndNumberFormatsReadTheSamePoints) {
  for (const bool big : {false, true})
    for (const bool floats : {true, false}) {
      C3dSpec s = gait(300);
      s.big_endian = big;
      s.floats = floats;
      s.scale = floats ? 0.01 : 0.1;  // int16 data: the largest coordinate (950 mm) / 32000, rounded up
      s.groups_last = big;             // parameters before their group records
      s.zero_offset_end = !floats;     // both ways of ending the records
      s.labels_in_first = floats ? 255 : 4;  // LABELS2 continues the list
      s.seen = [](size_t f, size_t p) { return !(p == 2 && f >= 100 && f < 110); };  // a gap in LHipAngles
      const std::string name = std::string(big ? "mips" : "intel") + (floats ? "_float" : "_int") + ".c3d";
      const C3dFile c = read_c3d(save(name, write_c3d(s)));
      ASSERT_EQ(c.frames, 300u) << name;
      ASSERT_EQ(c.labels.size(), 6u) << name;
      EXPECT_EQ(c.labels[5], "Pat01:RKneeAngles") << name;
      EXPECT_EQ(c.units, "mm");
      EXPECT_DOUBLE_EQ(c.rate_hz, 100.0);
      EXPECT_TRUE(c.warnings.empty()) << name;
      const double tol = floats ? 0.0 : 0.05 + 1e-5;  // int16 data: half a scale step
      for (size_t f = 0; f < c.frames; ++f)
        for (size_t p = 0; p < 6; ++p) {
          if (!s.seen(f, p)) {
            EXPECT_TRUE(std::isnan(c.at(f, p, 0))) << name << " frame " << f;
            continue;
          }
          const auto v = s.value(f, p);
          for (int k = 0; k < 3; ++k) ASSERT_NEAR(c.at(f, p, k), v[k], tol) << name << " frame " << f << " point " << p;
        }
      EXPECT_EQ(c.find("RHipAngles"), 4) << name;
      EXPECT_EQ(c.find("Pat01:RHipAngles"), -1) << "the prefix is matched off, not as part of the name";
      EXPECT_EQ(c.find("CentreOfMass"), -1);
    }
}

TEST(C3d, PlugInGaitAnglesGiveTheFlexionSeries) {
  C3dSpec s = gait(400);
  s.first_frame = 51;  // the lab's frame numbers: t = (51 - 1 + i) / 100
  s.seen = [](size_t f, size_t p) { return !(p == 4 && f == 7); };
  const std::string p = save("gait.c3d", write_c3d(s));
  for (const Side side : {Side::Left, Side::Right}) {
    const FlexionSeries f = read_flexion(p, side);
    ASSERT_EQ(f.t_s.size(), 400u);
    EXPECT_EQ(f.hip_column, side == Side::Left ? "Pat01:LHipAngles X" : "Pat01:RHipAngles X");
    EXPECT_EQ(f.time_column, "frame");
    for (size_t i = 0; i < 400; ++i) {
      ASSERT_NEAR(f.t_s[i], (50.0 + static_cast<double>(i)) / 100.0, 1e-12);
      if (side == Side::Right && i == 7) {
        EXPECT_TRUE(std::isnan(f.hip_deg[i])) << "a frame the angle was not seen is unusable";
        continue;
      }
      ASSERT_NEAR(f.hip_deg[i], hip_at(i), 2e-5);
      ASSERT_NEAR(f.knee_deg[i], knee_at(i), 2e-5);
    }
  }
  // Markers only: the message lists what the file has.
  C3dSpec m = gait(10);
  m.labels = {"LASI", "RASI"};
  const std::string markers = save("markers.c3d", write_c3d(m));
  EXPECT_EQ(message([&] { read_flexion(markers, Side::Right); }),
            markers + ": no Plug-in Gait angles RHipAngles and RKneeAngles among its 2 points (LASI,RASI)");
  // Two subjects in one file: which one is meant cannot be told.
  C3dSpec two = gait(10);
  two.labels[0] = "Pat02:RHipAngles";
  const std::string both = save("two.c3d", write_c3d(two));
  EXPECT_EQ(message([&] { read_flexion(both, Side::Right); }),
            both + ": two points are named RHipAngles ('Pat02:RHipAngles' and 'Pat01:RHipAngles'): more than one "
                   "subject in the file");
  // An angle no Euler angle can be names the frame (the lab's number).
  C3dSpec wild = gait(10);
  wild.first_frame = 1;
  wild.value = [](size_t f, size_t point) -> std::array<float, 3> {
    return {point == 4 && f == 3 ? 400.0f : 10.0f, 0.0f, 0.0f};
  };
  const std::string w = save("wild.c3d", write_c3d(wild));
  EXPECT_EQ(message([&] { read_flexion(w, Side::Right); }),
            w + ": frame 4: Pat01:RHipAngles X = 400 is not a joint angle in degrees (outside -180..180)");
}

TEST(C3d, DamagedFilesAreRefusedByOffsetOrParameterAndACutOffOneKeepsItsWholeFrames) {
  const std::string good = write_c3d(gait(200));
  auto refused = [&](const std::string& name, const std::string& bytes) {
    const std::string p = save(name, bytes);
    return std::make_pair(p, message([&] { read_c3d(p); }));
  };
  {
    auto [p, m] = refused("short.c3d", good.substr(0, 100));
    EXPECT_EQ(m, p + ": 100 bytes: too short for a C3D file (its header is 512)");
  }
  {
    std::string b = good;
    b[1] = 'x';
    auto [p, m] = refused("key.c3d", b);
    EXPECT_EQ(m, p + ": not a C3D file (its second byte is 120, not 80)");
  }
  {
    std::string b = good;
    b[0] = 100;  // the parameter section far beyond the end
    auto [p, m] = refused("far.c3d", b);
    EXPECT_EQ(m, p + ": byte 50691 (processor type) lies beyond the end of the file (" + std::to_string(b.size()) + " bytes)");
  }
  {
    std::string b = good;
    b[512 + 3] = 85;
    auto [p, m] = refused("dec.c3d", b);
    EXPECT_EQ(m, p + ": processor type 85 (DEC): its floating-point format is not read here; export the file with "
                     "Intel (PC) byte order");
  }
  {
    // A record whose data would run past the section: POINT:LABELS made
    // [32 x 255] in a one-block section.
    std::string b = good;
    const size_t name = b.find("LABELS");
    b[name + 6 + 2 + 1 + 1 + 1] = static_cast<char>(255);  // after the name: offset, type, ndim, dims[0]
    auto [p, m] = refused("record.c3d", b);
    EXPECT_EQ(m, p + ": the parameter record at byte " + std::to_string(name - 2) +
                     " (LABELS, 8160 bytes of data) runs past the parameter section");
  }
  {
    C3dSpec s = gait(10);
    s.labels_in_first = 255;
    std::string b = write_c3d(s);
    // POINT:USED (the first parameter after the two groups) made 9.
    const size_t used = b.find("USED") + 4 + 2 + 2;  // name, offset, type + dims byte
    b[used] = 9;
    auto [p, m] = refused("used.c3d", b);
    EXPECT_EQ(m, p + ": POINT:USED is 9 but POINT:LABELS names 6 points");
  }
  {
    // Cut inside frame 151: the 150 whole frames before it are read.
    C3dSpec s = gait(200);
    const std::string b = write_c3d(s);
    const size_t frame_bytes = (6 * 4 + 20) * 4;
    const size_t data_at = b.size() - 200 * frame_bytes;
    const std::string p = save("cut.c3d", b.substr(0, data_at + 150 * frame_bytes + 37));
    const C3dFile c = read_c3d(p);
    EXPECT_EQ(c.frames, 150u);
    ASSERT_EQ(c.warnings.size(), 1u);
    EXPECT_EQ(c.warnings[0], p + ": the data section ends inside frame 151 of 200 (the file is cut off?); 150 whole frames read");
    EXPECT_NEAR(c.at(149, 4, 0), hip_at(149), 1e-5);
  }
  {
    const std::string p = save("dir_missing.c3d", "");
    std::remove(p.c_str());
    EXPECT_EQ(message([&] { read_c3d(p); }), p + ": cannot open (missing or unreadable)");
  }
}

// A walk recorded as a lab would export it (Plug-in Gait angles and
// CentreOfMass in a C3D file) gives the pairs the CSV route gives for the
// same walk, to float precision: `bws dataset from-kinematics T.c3d
// --reference T.c3d`.
TEST(C3d, AWalkAsC3dGivesThePairsOfTheSameWalkAsCsv) {
  subject::WalkerConfig cfg;
  cfg.stand_s = 1.0;
  subject::VirtualWalker w(cfg, 3);
  std::vector<std::array<double, 3>> rows;  // hip, knee, com height [m]
  const std::string a = ::testing::TempDir() + "bws_c3d_walk_angles.csv", r = ::testing::TempDir() + "bws_c3d_walk_ref.csv";
  {
    std::ofstream fa(a), fr(r);
    fa << "time_s,hip_flexion_r_deg,knee_flexion_r_deg\n";
    fr << "time_s,com_height_m\n";
    char line[160];
    for (int i = 0; i < 2000; ++i) {
      const auto& st = w.step();
      // The values a float C3D holds: the CSV route gets them rounded alike.
      const float hip = static_cast<float>(deg(st.angles.hip[0].flexion)), knee = static_cast<float>(deg(st.angles.knee[0].flexion));
      const float com_mm = static_cast<float>(st.com_height_m * 1000.0);
      rows.push_back({hip, knee, com_mm});
      std::snprintf(line, sizeof line, "%.2f,%.9g,%.9g\n", i * 0.01, static_cast<double>(hip), static_cast<double>(knee));
      fa << line;
      std::snprintf(line, sizeof line, "%.2f,%.9g\n", i * 0.01, static_cast<double>(com_mm) / 1000.0);
      fr << line;
    }
  }
  C3dSpec s;
  s.frames = rows.size();
  s.labels = {"Sub:RHipAngles", "Sub:RKneeAngles", "Sub:CentreOfMass"};
  s.value = [&](size_t f, size_t p) -> std::array<float, 3> {
    if (p == 2) return {10.0f, 200.0f, static_cast<float>(rows[f][2])};
    return {static_cast<float>(rows[f][p]), 0.0f, 0.0f};
  };
  const std::string c3d = save("walk.c3d", write_c3d(s));
  const RecordedSubject subj{/*subject*/ 9, /*height_m*/ 1.70, /*leg_length_m*/ 0.901, /*speed_mps*/ 1.0, Side::Right};
  std::vector<std::string> notes;
  const estimation::Dataset from_c3d = dataset_from_kinematics_csv(c3d, c3d, subj, &notes);
  const estimation::Dataset from_csv = dataset_from_kinematics_csv(a, r, subj);
  test::expect_same_pairs(from_c3d, from_csv, 1e-6);
  if (HasFatalFailure()) return;
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0], c3d + ": reference = Sub:CentreOfMass Z in metres, 2000 of 2000 frames seen");
  // A file without the point, or in a unit that is not a length it knows.
  C3dSpec no_com = s;
  no_com.labels[2] = "Sub:LASI";
  const std::string p = save("nocom.c3d", write_c3d(no_com));
  EXPECT_EQ(message([&] { dataset_from_kinematics_csv(c3d, p, subj); }),
            p + ": no CentreOfMass point (Plug-in Gait's whole-body centre of mass) among its 3 points, for the "
                "reference height");

  // The hip joint centres' or the pelvis markers' mean height instead
  // (--reference-point hjc | pelvis), 40 and 30 mm either side of it.
  C3dSpec points = s;
  points.labels = {"Sub:RHipAngles", "Sub:RKneeAngles", "Sub:CentreOfMass", "Sub:LHJC", "Sub:RHJC",
                   "Sub:LASI",       "Sub:RASI",        "Sub:LPSI",         "Sub:RPSI"};
  static constexpr std::array<float, 9> kOffset{0, 0, 0, -40, 40, 30, 30, -30, -30};
  points.value = [&](size_t f, size_t point) -> std::array<float, 3> {
    if (point >= 2) return {10.0f, 200.0f, static_cast<float>(rows[f][2]) + kOffset[point]};
    return {static_cast<float>(rows[f][point]), 0.0f, 0.0f};
  };
  const std::string pc3d = save("points.c3d", write_c3d(points));
  test::expect_reference_points_give_the_csv_pairs(c3d, pc3d, subj, from_csv, 1e-6, "Sub:", "2000 of 2000 frames seen");
  points.labels[8] = "Sub:RPSX";
  const std::string no_rpsi = save("no_rpsi.c3d", write_c3d(points));
  RecordedSubject pelvis = subj;
  pelvis.reference_point = ReferencePoint::PelvisMarkers;
  EXPECT_EQ(message([&] { dataset_from_kinematics_csv(c3d, no_rpsi, pelvis); }),
            no_rpsi + ": no RPSI point (the pelvis markers) among its 9 points, for the reference height");
}

// Seeded damage of a valid file: every result is a read or a bws::Error,
// never a crash or a read past the buffer (this suite runs under ASan too).
TEST(C3d, RandomDamageIsReadOrRefusedNeverACrash) {
  C3dSpec s = gait(60);
  s.labels_in_first = 3;
  const std::string good = write_c3d(s);
  std::mt19937 rng(20261225);
  int read = 0, refused = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string b = good;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % (trial % 2 == 0 ? 1536 : b.size());  // half in the header and parameters
      b[at] = static_cast<char>(rng() % 256);
    }
    if (trial % 7 == 0) b.resize(rng() % b.size());
    const std::string p = save("damaged.c3d", b);
    try {
      const C3dFile c = read_c3d(p);
      EXPECT_EQ(c.xyz.size(), c.frames * c.labels.size() * 3);
      ++read;
    } catch (const Error&) {
      ++refused;
    }
  }
  EXPECT_EQ(read + refused, 400);
  EXPECT_GT(refused, 0);
  EXPECT_GT(read, 0);
}

}  // namespace
}  // namespace bws::datasets
