// The Vicon Nexus text export (datasets/nexus_export.hpp), laid out as Nexus
// writes it: sections (Devices with sub-frames, Model Outputs, Trajectories),
// the "Subject:" prefix, units lines, gaps; comma- and tab-separated, with a
// byte-order mark and Windows line ends. Plug-in Gait angles and centre of
// mass through read_flexion() and dataset_from_kinematics_csv() give what
// the documented CSV forms of the same walk give; bad files are refused by
// file and line, by their text.
#include "core/error.hpp"
#include "core/rotation.hpp"
#include "datasets/flexion_table.hpp"
#include "datasets/nexus_export.hpp"
#include "datasets/recorded.hpp"
#include "subject/walker.hpp"

#include "error_text.hpp"
#include "flexion_walk.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace bws::datasets {
namespace {

using test::message;

using test::hip_at;
using test::knee_at;

std::string save_export(const std::string& name, const std::string& text) {
  const std::string p = ::testing::TempDir() + "bws_nexus_" + name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.12g", v);
  return b;
}

// How Nexus lays a trial out: a Devices section at 1000 Hz (ten sub-frames
// per frame), the Model Outputs at 100 Hz, a Trajectories section. `frames`
// model-output rows from frame `first`; row(i) gives the cells after
// Frame,Sub Frame of model-output row i.
struct Layout {
  char sep = ',';
  const char* eol = "\n";
  bool bom = false;
  bool units = true;
  int first = 1;
  int frames = 600;
  std::string outputs = ",,Pat01:LAnkleAngles,,,Pat01:RHipAngles,,,Pat01:RKneeAngles,,,Pat01:CentreOfMass,,";
  std::string unit_line = ",,deg,deg,deg,deg,deg,deg,deg,deg,deg,mm,mm,mm";
  std::function<std::string(int)> row = [](int i) {
    const int f = i;  // flexion as in the CSV forms' row i
    return "1,2,3," + num(hip_at(f)) + ",0.5,-1.5," + num(knee_at(f)) + ",0.25,0.75,10,200,950";
  };
  // Trajectories: the first `markers` of LASI, RASI, LPSI, RPSI; with
  // marker_row, one row per model-output frame (its X,Y,Z cells), else one
  // frame of LASI.
  int markers = 1;
  std::function<std::string(int)> marker_row;
};

std::string with_separator(std::string line, char sep) {
  if (sep != ',')
    for (char& c : line)
      if (c == ',') c = sep;
  return line;
}

std::string nexus_text(const Layout& l) {
  std::string t = l.bom ? "\xEF\xBB\xBF" : "";
  auto line = [&](const std::string& s) { t += with_separator(s, l.sep) + l.eol; };
  line("Devices");
  line("1000");
  line(",,Force Plate 1 - Force,,");
  line("Frame,Sub Frame,Fx,Fy,Fz");
  line(",,N,N,N");
  for (int f = 0; f < 3; ++f)
    for (int s = 0; s < 10; ++s) line(std::to_string(l.first + f) + "," + std::to_string(s) + ",0.1,0.2,700");
  line("");
  line("Model Outputs");
  line("100");
  line(l.outputs);
  line("Frame,Sub Frame,X,Y,Z,X,Y,Z,X,Y,Z,X,Y,Z");
  if (l.units) line(l.unit_line);
  for (int i = 0; i < l.frames; ++i) line(std::to_string(l.first + i) + ",0," + l.row(i));
  line("");
  line("Trajectories");
  line("100");
  std::string names = ",", frame = "Frame,Sub Frame", units = ",";
  for (int m = 0; m < l.markers; ++m) {
    names += std::string(",Pat01:") + std::array<const char*, 4>{"LASI", "RASI", "LPSI", "RPSI"}[static_cast<size_t>(m)] + ",,";
    frame += ",X,Y,Z";
    units += ",mm,mm,mm";
  }
  line(names);
  line(frame);
  line(units);
  if (!l.marker_row) line(std::to_string(l.first) + ",0,-120,300,950");
  for (int i = 0; l.marker_row && i < l.frames; ++i) line(std::to_string(l.first + i) + ",0," + l.marker_row(i));
  return t;
}

void expect_exported_walk(const FlexionSeries& f, double t0) {
  ASSERT_EQ(f.t_s.size(), 600u);
  for (int i = 0; i < 600; ++i) {
    ASSERT_NEAR(f.t_s[static_cast<size_t>(i)], t0 + i * 0.01, 1e-12) << f.path << " row " << i;
    ASSERT_NEAR(f.hip_deg[static_cast<size_t>(i)], hip_at(i), 1e-9) << f.path << " row " << i;
    ASSERT_NEAR(f.knee_deg[static_cast<size_t>(i)], knee_at(i), 1e-9) << f.path << " row " << i;
  }
}

TEST(NexusExport, SectionsOutputsUnitsAndGapsAreReadAsLaidOut) {
  Layout l;
  l.first = 215;  // a trial cropped to frames 215..814
  l.row = [](int i) {
    // frame 2 of the rows: RHipAngles not computed (a gap: empty cells)
    if (i == 2) return std::string("1,2,3,,,,30,0.25,0.75,10,200,950");
    return "1,2,3," + num(hip_at(i)) + ",0.5,-1.5," + num(knee_at(i)) + ",0.25,0.75,10,200,950";
  };
  const std::string p = save_export("layout.csv", nexus_text(l));
  ASSERT_TRUE(is_nexus_export(p));
  const NexusExport x = read_nexus_export(p);
  ASSERT_EQ(x.sections.size(), 3u);
  EXPECT_EQ(x.sections[0].name, "Devices");
  EXPECT_EQ(x.sections[0].rate_hz, 1000.0);
  EXPECT_EQ(x.sections[0].table.rows.size(), 30u);
  const NexusSection& m = x.section("Model Outputs", "");
  EXPECT_EQ(m.rate_hz, 100.0);
  EXPECT_EQ(m.line, 37);
  ASSERT_EQ(m.outputs.size(), 4u);
  EXPECT_EQ(m.outputs[1].label, "Pat01:RHipAngles");
  EXPECT_EQ(m.outputs[1].first_column, 5u);
  const int com = m.find("CentreOfMass");
  ASSERT_EQ(com, 3);
  EXPECT_EQ(m.column(3, "Z"), "Pat01:CentreOfMass Z");
  EXPECT_EQ(m.unit(3, "Z"), "mm");
  EXPECT_EQ(m.find("LHipAngles"), -1);
  const std::vector<double> t = m.times_s();
  ASSERT_EQ(t.size(), 600u);
  EXPECT_DOUBLE_EQ(t[0], 2.14);  // frame 215: (215 - 1) / 100 s, as for a C3D file's first frame
  EXPECT_EQ(m.table.rows[2][5], "");
  EXPECT_EQ(message([&] { m.column(1, "W"); }),
            p + ":40: section 'Model Outputs': Pat01:RHipAngles has no component W (it has X,Y,Z)");
  EXPECT_EQ(message([&] { x.section("Joints", "export the joints"); }),
            p + ": no 'Joints' section (it has: Devices,Model Outputs,Trajectories); export the joints");

  const FlexionSeries f = read_flexion(p, Side::Right);
  EXPECT_EQ(f.hip_column, "Pat01:RHipAngles X");
  EXPECT_EQ(f.knee_column, "Pat01:RKneeAngles X");
  EXPECT_EQ(f.time_column, "Frame");
  EXPECT_TRUE(std::isnan(f.hip_deg[2]));
  EXPECT_EQ(f.knee_deg[2], 30.0);
  EXPECT_TRUE(f.notes.empty());
}

// What a caller reads of an export is a few columns of one section: with a
// selection the other sections' rows are skipped (not even checked: a
// damaged force-plate row does not stop the angles being read) and of the
// section read only Frame, Sub Frame and the outputs named are kept. The
// columns kept read as without a selection.
TEST(NexusExport, ASelectionKeepsOnlyTheColumnsItNames) {
  std::string text = nexus_text(Layout{});
  const size_t at = text.find("1,3,0.1,0.2,700");  // a Devices row: made too wide and not a number
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 15, "1,3,0.1,abc,700,9,9,9");
  const std::string p = save_export("selected.csv", text);
  const NexusSelection wanted{"Model Outputs", {"RKneeAngles", "CentreOfMass"}};
  const NexusExport x = read_nexus_export(p, &wanted);
  ASSERT_EQ(x.sections.size(), 3u);
  EXPECT_FALSE(x.sections[0].rows_read);
  EXPECT_TRUE(x.sections[0].table.rows.empty());
  EXPECT_FALSE(x.sections[2].rows_read);
  const NexusSection& m = x.section("Model Outputs", "");
  ASSERT_TRUE(m.rows_read);
  EXPECT_EQ(m.table.header, (std::vector<std::string>{"Frame", "Sub Frame", "Pat01:RKneeAngles X", "Pat01:RKneeAngles Y",
                                                      "Pat01:RKneeAngles Z", "Pat01:CentreOfMass X",
                                                      "Pat01:CentreOfMass Y", "Pat01:CentreOfMass Z"}));
  ASSERT_EQ(m.outputs.size(), 4u) << "every output is still listed, for messages and the subject check";
  EXPECT_EQ(m.outputs[1].first_column, NexusOutput::kNotRead);
  EXPECT_EQ(m.column(2, "X"), "Pat01:RKneeAngles X");
  EXPECT_EQ(m.unit(3, "Z"), "mm");
  ASSERT_EQ(m.table.rows.size(), 600u);
  const NexusExport whole = read_nexus_export(save_export("whole.csv", nexus_text(Layout{})));
  const NexusSection& all = whole.section("Model Outputs", "");
  for (const char* column : {"Frame", "Pat01:RKneeAngles X", "Pat01:CentreOfMass Z"})
    EXPECT_EQ(m.table.numbers(column), all.table.numbers(column)) << column;
  EXPECT_EQ(m.table.line, all.table.line);
  // Without the selection the damaged Devices row is refused, by its line.
  EXPECT_EQ(message([&] { read_nexus_export(p); }), p + ":9: section 'Devices': row has 8 cells, its Frame line (line 4) has 5");
  // Two subjects among the outputs named are refused while reading.
  Layout two;
  two.outputs = ",,Pat01:RHipAngles,,,Pat02:RHipAngles,,,Pat01:RKneeAngles,,,Pat01:CentreOfMass,,";
  const NexusSelection hip{"Model Outputs", {"RHipAngles"}};
  const std::string q = save_export("two.csv", nexus_text(two));
  EXPECT_EQ(message([&] { read_nexus_export(q, &hip); }),
            q + ": two outputs are named RHipAngles ('Pat01:RHipAngles' and 'Pat02:RHipAngles'): more than one subject "
                "in the file");
}

// The same walk as the documented CSV forms (test_flexion_table.cpp's), in
// every way Nexus writes its export: comma or tab, a byte-order mark and
// Windows line ends, no units line, angles in radians.
TEST(NexusExport, PlugInGaitAnglesGiveTheSameSeriesInEveryLayout) {
  expect_exported_walk(read_flexion(save_export("plain.csv", nexus_text(Layout{})), Side::Right), 0.0);
  Layout tabs;
  tabs.sep = '\t';
  tabs.eol = "\r\n";
  tabs.bom = true;
  const std::string txt = save_export("tabs.txt", nexus_text(tabs));
  expect_exported_walk(read_flexion(txt, Side::Right), 0.0);

  Layout bare;
  bare.units = false;
  const std::string b = save_export("nounits.csv", nexus_text(bare));
  const FlexionSeries fb = read_flexion(b, Side::Right);
  expect_exported_walk(fb, 0.0);
  ASSERT_EQ(fb.notes.size(), 2u);
  EXPECT_EQ(fb.notes[0], b + ": no units line; Pat01:RHipAngles X read as degrees (Plug-in Gait's unit)");

  Layout rad;
  rad.unit_line = ",,deg,deg,deg,rad,rad,rad,rad,rad,rad,mm,mm,mm";
  rad.row = [](int i) {
    return "1,2,3," + num(hip_at(i) / kDegPerRad) + ",0,0," + num(knee_at(i) / kDegPerRad) + ",0,0,10,200,950";
  };
  expect_exported_walk(read_flexion(save_export("rad.csv", nexus_text(rad)), Side::Right), 0.0);

  // The left side's outputs, named without a subject prefix.
  Layout left;
  left.outputs = ",,LHipAngles,,,LKneeAngles,,,RHipAngles,,,CentreOfMass,,";
  left.row = [](int i) { return num(hip_at(i)) + ",0,0," + num(knee_at(i)) + ",0,0,1,2,3,10,200,950"; };
  const std::string lp = save_export("left.csv", nexus_text(left));
  expect_exported_walk(read_flexion(lp, Side::Left), 0.0);
  EXPECT_EQ(message([&] { read_flexion(lp, Side::Right); }),
            lp + ":39: no Plug-in Gait angles RHipAngles and RKneeAngles among its 4 model outputs "
                 "(LHipAngles,LKneeAngles,RHipAngles,CentreOfMass)");

  // A plain CSV is still read as one.
  const std::string own = save_export("own.csv", "time_s,hip_flexion_deg,knee_flexion_deg\n0,1,2\n0.01,1,2\n");
  EXPECT_FALSE(is_nexus_export(own));
  EXPECT_EQ(read_flexion(own, Side::Right).hip_column, "hip_flexion_deg");
}

TEST(NexusExport, BadExportsAreRefusedNamingFileAndLine) {
  // Line numbers: Devices takes lines 1-35 and a blank 36; Model Outputs'
  // name is line 37 here (no blank line before Devices), its rate 38, names
  // 39, Frame line 40, units 41, rows from 42.
  struct Case {
    const char* name;
    std::function<void(Layout&)> layout;     // a change to the layout, or
    std::function<void(std::string&)> text;  // one to the written text
    std::string expected;                    // after "path"
  };
  auto replace = [](std::string& t, const std::string& from, const std::string& to) {
    const size_t at = t.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
  };
  const std::vector<Case> cases = {
      {"rate", nullptr, [&](std::string& t) { replace(t, "Model Outputs\n100\n", "Model Outputs\nfast\n"); },
       ":38: section 'Model Outputs': its rate 'fast' is not a positive number of Hz"},
      {"zero_rate", nullptr, [&](std::string& t) { replace(t, "Model Outputs\n100\n", "Model Outputs\n0\n"); },
       ":38: section 'Model Outputs': its rate '0' is not a positive number of Hz"},
      {"no_frame_line",
       nullptr, [&](std::string& t) { replace(t, "Frame,Sub Frame,X,Y,Z,X,Y,Z,X,Y,Z", "Time,X,Y,Z,X,Y,Z,X,Y,Z"); },
       ":40: expected the line 'Frame,Sub Frame,...' of the section named on line 37 ('Model Outputs') (a Vicon Nexus "
       "export section: its name alone on a line, its rate in Hz, the outputs' names, the line 'Frame,Sub Frame,...', "
       "the units, then one row per frame)"},
      {"cell", [](Layout& l) { l.row = [](int i) { return std::string(i == 3 ? "1,2,3,abc,0,0,30,0,0,1,2,3" : "1,2,3,10,0,0,30,0,0,1,2,3"); }; }, nullptr,
       ":45: column 'Pat01:RHipAngles X': 'abc' is not a number"},
      {"angle", [](Layout& l) { l.row = [](int i) { return std::string(i == 1 ? "1,2,3,362,0,0,30,0,0,1,2,3" : "1,2,3,10,0,0,30,0,0,1,2,3"); }; }, nullptr,
       ":43: column 'Pat01:RHipAngles X': 362 is not a joint angle in degrees (outside -180..180)"},
      {"wide", [](Layout& l) { l.row = [](int i) { return std::string(i == 0 ? "1,2,3,10,0,0,30,0,0,1,2,3,4" : "1,2,3,10,0,0,30,0,0,1,2,3"); }; }, nullptr,
       ":42: section 'Model Outputs': row has 15 cells, its Frame line (line 40) has 14"},
      {"frames", nullptr, [&](std::string& t) { replace(t, "\n3,0,1,2,3,", "\n2,0,1,2,3,"); },
       ":44: column 'Frame' is not increasing (2.000000 then 2.000000)"},
      {"unit", [](Layout& l) { l.unit_line = ",,deg,deg,deg,grad,grad,grad,deg,deg,deg,mm,mm,mm"; }, nullptr,
       ":41: Pat01:RHipAngles X is in 'grad', not deg or rad"},
      {"two_subjects", [](Layout& l) { l.outputs = ",,Pat01:RHipAngles,,,Pat02:RHipAngles,,,Pat01:RKneeAngles,,,Pat01:CentreOfMass,,"; }, nullptr,
       ": two outputs are named RHipAngles ('Pat01:RHipAngles' and 'Pat02:RHipAngles'): more than one subject in the file"},
      {"no_model_outputs", nullptr, [&](std::string& t) { replace(t, "Model Outputs\n", "Segments\n"); },
       ": no 'Model Outputs' section (it has: Devices,Segments,Trajectories); the joint angles are Plug-in Gait's model "
       "outputs (export them with the trial)"},
      // A separator added on the names line: the names after it sit one column late.
      {"names_shifted", nullptr, [&](std::string& t) { replace(t, ",,Pat01:LAnkleAngles,", ",,Pat01:LAnkleAngles,,"); },
       ":39: section 'Model Outputs': Pat01:LAnkleAngles has component X twice (X,Y,Z,X): its name and the Frame line "
       "(line 40) do not line up"},
      {"no_rows", [](Layout& l) { l.frames = 0; }, nullptr,
       ":37: section 'Model Outputs' has no rows"},
      {"ends_early", nullptr, [&](std::string& t) { t.resize(t.find("Trajectories") + 17); },
       ":643: the file ends before the line 'Frame,Sub Frame,...' of the section named here ('Trajectories') (a Vicon "
       "Nexus export section: its name alone on a line, its rate in Hz, the outputs' names, the line 'Frame,Sub "
       "Frame,...', the units, then one row per frame)"},
  };
  for (const Case& c : cases) {
    Layout l;
    if (c.layout) c.layout(l);
    std::string text = nexus_text(l);
    if (c.text) c.text(text);
    const std::string p = save_export(std::string("bad_") + c.name + ".csv", text);
    EXPECT_EQ(message([&] { read_flexion(p, Side::Right); }), p + c.expected) << c.name;
  }
}

// A file cut off inside its last row keeps the rows before it, with a note;
// a model-output row that is merely short (its last outputs not computed in
// that frame) reads as gaps.
TEST(NexusExport, ACutOffLastRowIsLeftOutAndAShortRowIsAGap) {
  Layout l;
  std::string text = nexus_text(l);
  text.resize(text.find("Trajectories") - 1);  // the Model Outputs section last, its blank line gone
  text.resize(text.size() - 1);                // its last row's newline gone ...
  text.resize(text.rfind(',') + 1);            // ... and cut after a separator
  const std::string p = save_export("cut.csv", text);
  const FlexionSeries f = read_flexion(p, Side::Right);
  ASSERT_EQ(f.t_s.size(), 599u);
  ASSERT_EQ(f.notes.size(), 1u);
  EXPECT_EQ(f.notes[0], p + ":641: the file ends inside this row (no newline, fewer cells than the rows before: cut "
                            "off?); row left out");
  Layout s;
  s.row = [](int i) { return "1,2,3," + num(hip_at(i)) + ",0,0" + (i == 5 ? std::string() : "," + num(knee_at(i)) + ",0,0,10,200,950"); };
  const FlexionSeries g = read_flexion(save_export("short.csv", nexus_text(s)), Side::Right);
  EXPECT_TRUE(std::isnan(g.knee_deg[5]));
  EXPECT_NEAR(g.hip_deg[5], hip_at(5), 1e-9);
}

// A walk exported from Nexus (Plug-in Gait angles and CentreOfMass in one
// file) gives the pairs the CSV route gives for the same walk: `bws dataset
// from-kinematics T.csv --reference T.csv`.
TEST(NexusExport, AWalkAsANexusExportGivesThePairsOfTheSameWalkAsCsv) {
  subject::WalkerConfig cfg;
  cfg.stand_s = 1.0;
  subject::VirtualWalker w(cfg, 3);
  const std::string a = ::testing::TempDir() + "bws_nexus_walk_angles.csv", r = ::testing::TempDir() + "bws_nexus_walk_ref.csv";
  std::vector<std::string> rows;
  {
    std::ofstream fa(a), fr(r);
    fa << "time_s,hip_flexion_r_deg,knee_flexion_r_deg\n";
    fr << "time_s,com_height_m\n";
    for (int i = 0; i < 2000; ++i) {
      const auto& st = w.step();
      const std::string hip = num(deg(st.angles.hip[0].flexion)), knee = num(deg(st.angles.knee[0].flexion));
      const std::string com_mm = num(st.com_height_m * 1000.0);
      const std::string t = num(i * 0.01);
      fa << t << "," << hip << "," << knee << "\n";
      fr << t << "," << num(std::stod(com_mm) / 1000.0) << "\n";
      rows.push_back("0,0,0," + hip + ",0,0," + knee + ",0,0,10,200," + com_mm);
    }
  }
  Layout l;
  l.frames = 2000;
  l.row = [&](int i) { return rows[static_cast<size_t>(i)]; };
  const std::string x = save_export("walk.csv", nexus_text(l));
  const RecordedSubject subj{/*subject*/ 9, /*height_m*/ 1.70, /*leg_length_m*/ 0.901, /*speed_mps*/ 1.0, Side::Right};
  std::vector<std::string> notes;
  const estimation::Dataset from_nexus = dataset_from_kinematics_csv(x, x, subj, &notes);
  const estimation::Dataset from_csv = dataset_from_kinematics_csv(a, r, subj);
  test::expect_same_pairs(from_nexus, from_csv, 1e-9);
  if (HasFatalFailure()) return;
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0], x + ": reference = Pat01:CentreOfMass Z in metres, 2000 of 2000 frames computed");
  // Without the output, or in a unit that is not a length it knows.
  Layout no_com = l;
  no_com.outputs = ",,Pat01:LAnkleAngles,,,Pat01:RHipAngles,,,Pat01:RKneeAngles,,,Pat01:LASI,,";
  const std::string p = save_export("nocom.csv", nexus_text(no_com));
  EXPECT_EQ(message([&] { dataset_from_kinematics_csv(x, p, subj); }),
            p + ":39: no CentreOfMass output (Plug-in Gait's whole-body centre of mass) among its 4 model outputs, for "
                "the reference height");
  Layout inches = l;
  inches.unit_line = ",,deg,deg,deg,deg,deg,deg,deg,deg,deg,in,in,in";
  const std::string q = save_export("inches.csv", nexus_text(inches));
  EXPECT_EQ(message([&] { dataset_from_kinematics_csv(x, q, subj); }),
            q + ":41: Pat01:CentreOfMass Z is in 'in', not mm or m: the reference height's unit is unknown");

  // The hip joint centres (modelled markers, in Model Outputs) or the pelvis
  // markers (Trajectories) instead, 40 and 30 mm either side of the same
  // height: --reference-point hjc | pelvis.
  Layout points = l;
  points.outputs = ",,Pat01:LHJC,,,Pat01:RHipAngles,,,Pat01:RKneeAngles,,,Pat01:RHJC,,";
  points.unit_line = ",,mm,mm,mm,deg,deg,deg,deg,deg,deg,mm,mm,mm";
  points.markers = 4;
  auto height = [&](int i) { return std::stod(rows[static_cast<size_t>(i)].substr(rows[static_cast<size_t>(i)].rfind(',') + 1)); };
  points.row = [&](int i) {
    const std::string& row = rows[static_cast<size_t>(i)];
    const size_t hip = row.find(',', row.find(',', row.find(',') + 1) + 1);  // after "0,0,0"
    return "0,0," + num(height(i) - 40) + row.substr(hip, row.rfind(',') - hip) + "," + num(height(i) + 40);
  };
  points.marker_row = [&](int i) {
    const double z = height(i);
    return "0,0," + num(z + 30) + ",0,0," + num(z + 30) + ",0,0," + num(z - 30) + ",0,0," + num(z - 30);
  };
  const std::string px = save_export("points.csv", nexus_text(points));
  test::expect_reference_points_give_the_csv_pairs(x, px, subj, from_csv, 1e-9, "Pat01:", "2000 of 2000 frames computed");
  RecordedSubject hjc = subj;
  hjc.reference_point = ReferencePoint::HipJointCentres;
  EXPECT_EQ(message([&] { dataset_from_kinematics_csv(x, x, hjc); }),
            x + ":39: no LHJC or RHJC output (Plug-in Gait's hip joint centres) among its 4 model outputs, for the "
                "reference height");
  RecordedSubject pelvis = subj;
  pelvis.reference_point = ReferencePoint::PelvisMarkers;
  EXPECT_EQ(message([&] { dataset_from_kinematics_csv(x, x, pelvis); }),
            x + ":" + std::to_string(2000 + 45) + ": no RASI or LPSI or RPSI trajectory (the pelvis markers) among its 1 "
                "trajectory, for the reference height");
  EXPECT_EQ(message([&] { dataset_from_kinematics_csv(a, r, pelvis); }),
            r + ": a reference CSV gives its com_height_m column; the reference point (hip joint centres, pelvis "
                "markers) is chosen in a C3D file or Nexus export");
}

}  // namespace
}  // namespace bws::datasets
