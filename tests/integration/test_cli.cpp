// The `bws` program driven as a user drives it: exit codes, one-line errors,
// --help on every subcommand, and byte-identical sessions for one seed.
#include "cli_runner.hpp"
#include "support/child_process.hpp"

#include <gmock/gmock.h>
#include <nlohmann/json.hpp>
#include <Eigen/Geometry>

#include <array>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

using namespace bws_cli;
namespace fs = std::filesystem;

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* c : {"simulate", "kinematics", "dataset", "train", "eval", "estimate", "identify", "can", "sim-drive",
                        "protocol", "run", "check"}) {
    const CliResult r = run(std::string(c) + " --help");
    EXPECT_EQ(r.code, 0) << c;
    EXPECT_NE(r.out.find(std::string("usage: bws ") + c), std::string::npos) << r.out;
  }
  EXPECT_EQ(run("--help").code, 0);
}

TEST(Cli, ErrorsAreOneLineAndNonZero) {
  CliResult r = run("simulate --speed fast");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws simulate: --speed expects a number, got 'fast'\n");
  r = run("simulate --speed 3");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws simulate: --speed must be in [0.4, 1.8], got 3\n");
  r = run("simulate --bogus 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws simulate: unknown option --bogus (see --help)\n");
  r = run("frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws: unknown command 'frobnicate' (bws --help lists them)\n");
  r = run("kinematics /nonexistent.sto --out /tmp/x.csv");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("/nonexistent.sto"), std::string::npos) << r.err;
}

TEST(Cli, SimulateWritesASessionAndIsByteIdenticalForOneSeed) {
  const fs::path a = fresh_dir("a"), b = fresh_dir("b");
  const std::string common = "simulate --duration 20 --seed 7 --profile hemiplegic --severity III --speed 0.8 --out ";
  const CliResult ra = run(common + a.string());
  const CliResult rb = run(common + b.string());
  ASSERT_EQ(ra.code, 0) << ra.err;
  ASSERT_EQ(rb.code, 0) << rb.err;
  const fs::path sa = last_line(ra.out), sb = last_line(rb.out);
  ASSERT_TRUE(fs::is_directory(sa)) << ra.out;
  EXPECT_EQ(sa.parent_path(), a);
  ASSERT_TRUE(fs::exists(sa / "events.lcmlog"));
  ASSERT_TRUE(fs::exists(sa / "manifest.json"));
  const std::string log = slurp(sa / "events.lcmlog");
  EXPECT_GT(log.size(), 100000u);
  EXPECT_EQ(log, slurp(sb / "events.lcmlog"));
  int csv_files = 0;
  for (const auto& e : fs::directory_iterator(sa / "csv")) {
    ++csv_files;
    EXPECT_EQ(slurp(e.path()), slurp(sb / "csv" / e.path().filename())) << e.path();
  }
  EXPECT_GE(csv_files, 9);
  // The shipped default model runs the estimation hop without any training first.
  EXPECT_TRUE(fs::exists(sa / "csv" / "BWS_COM_PREDICTION.csv"));
  EXPECT_NE(slurp(sa / "manifest.json").find("default.bwsm@sha256:"), std::string::npos);
  EXPECT_NE(ra.out.find("CoM predictions: "), std::string::npos) << ra.out;
  // A different seed gives a different log.
  const fs::path c = fresh_dir("c");
  const CliResult rc = run("simulate --duration 20 --seed 8 --profile hemiplegic --severity III --speed 0.8 --out " + c.string());
  ASSERT_EQ(rc.code, 0) << rc.err;
  EXPECT_NE(slurp(fs::path(last_line(rc.out)) / "events.lcmlog"), log);
  fs::remove_all(a);
  fs::remove_all(b);
  fs::remove_all(c);
}

// A recording given as one file per sensor, as Xsens software exports it,
// gives the same joint angles and cycles as the same recording in one file.
TEST(Cli, KinematicsOfPerSensorFilesMatchesTheSameRecordingInOneFile) {
  const fs::path dir = fresh_dir("per_sensor");
  const fs::path imu = dir / "imu.csv";
  ASSERT_EQ(run("simulate --duration 12 --seed 3 --imu-csv " + imu.string() + " --out " + (dir / "s").string()).code, 0);
  const auto table = rows(imu);  // header skipped; time_s, then w,x,y,z per segment: pelvis, thigh_r, ..., shank_l
  ASSERT_EQ(table.size(), 1200u);
  const char* names[] = {"pelvis", "thigh_r", "shank_r", "thigh_l", "shank_l"};
  const char* options[] = {"--pelvis", "--thigh-r", "--shank-r", "--thigh-l", "--shank-l"};
  std::string by_time, by_packet;
  for (int k = 0; k < 5; ++k) {
    // With time: a DOT-like CSV. With packets: an MT Manager export whose
    // counter wraps mid-walk (the file's rows start at packet 65000).
    std::ofstream t(dir / (std::string(names[k]) + ".csv")), p(dir / (std::string(names[k]) + ".txt"));
    t << "time_s,Quat_W,Quat_X,Quat_Y,Quat_Z\n";
    p << "// Update Rate: 100.0Hz\nPacketCounter\tSampleTimeFine\tQuat_q0\tQuat_q1\tQuat_q2\tQuat_q3\n";
    for (size_t i = 0; i < table.size(); ++i) {
      const auto& row = table[i];
      t << row[0];
      p << (65000 + i) % 65536 << '\t';  // then an empty SampleTimeFine
      for (int c = 0; c < 4; ++c) {
        t << ',' << row[1 + 4 * k + c];
        p << '\t' << row[1 + 4 * k + c];
      }
      t << '\n';
      p << '\n';
    }
    by_time += std::string(" ") + options[k] + " " + (dir / (std::string(names[k]) + ".csv")).string();
    by_packet += std::string(" ") + options[k] + " " + (dir / (std::string(names[k]) + ".txt")).string();
  }
  const CliResult one = run("kinematics " + imu.string() + " --out " + (dir / "one.csv").string());
  const CliResult split = run("kinematics" + by_time + " --out " + (dir / "split.csv").string());
  const CliResult xsens = run("kinematics" + by_packet + " --out " + (dir / "xsens.csv").string());
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(split.code, 0) << split.err;
  ASSERT_EQ(xsens.code, 0) << xsens.err;
  EXPECT_EQ(slurp(dir / "split.csv"), slurp(dir / "one.csv")) << "same times, same quaternions: the same bytes";
  // By packet the times are packet / 100 Hz, so the angles are compared.
  const auto a = rows(dir / "one.csv"), b = rows(dir / "xsens.csv");
  ASSERT_EQ(a.size(), 1200u);
  ASSERT_EQ(b.size(), 1200u);
  for (size_t i = 0; i < a.size(); i += 37) {
    EXPECT_NEAR(std::stod(b[i][0]), std::stod(a[i][0]), 1e-9);
    for (size_t c = 1; c < 7; ++c) {  // flexion angles and cycle numbers
      if (a[i][c].empty()) {
        EXPECT_TRUE(b[i][c].empty()) << "row " << i << " column " << c;
        continue;
      }
      EXPECT_NEAR(std::stod(b[i][c]), std::stod(a[i][c]), 1e-6) << "row " << i << " column " << c;
    }
  }
  // Bad combinations are usage errors.
  CliResult r = run("kinematics --pelvis " + (dir / "pelvis.txt").string() + " --out " + (dir / "x.csv").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, ::testing::HasSubstr("kinematics: missing --thigh-r and --shank-r (or --thigh-l and --shank-l): "
                                          "no leg's sensors, so no joint angle"));
  r = run("kinematics --pelvis " + (dir / "pelvis.txt").string() + " --shank-r " + (dir / "shank_r.txt").string() +
          " --out " + (dir / "x.csv").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, ::testing::HasSubstr("kinematics: missing --thigh-r (--shank-r is there): a leg needs both"));
  r = run("kinematics " + imu.string() + by_time + " --out " + (dir / "x.csv").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, ::testing::HasSubstr("give FILE or the per-sensor files (--pelvis ...), not both"));
  r = run("kinematics " + dir.string() + " --out " + (dir / "x.csv").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr(dir.string() + ": is a folder, not a recording"));
  // The waist and the right leg alone: the right leg's angles and cycles, the
  // left's fields empty, and `bws estimate --side l` says why it has none.
  {
    auto file = [&](const char* name) { return (dir / (std::string(name) + ".csv")).string(); };
    r = run("kinematics --pelvis " + file("pelvis") + " --thigh-r " + file("thigh_r") + " --shank-r " +
            file("shank_r") + " --out " + (dir / "right.csv").string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr(file("pelvis") + ": a recording of the right leg only (no thigh_l or "
                                            "shank_l sensor): the left leg's angles stay empty"));
    const auto right = rows(dir / "right.csv");
    ASSERT_EQ(right.size(), a.size());
    int cycles_both = 0, cycles_right = 0;
    double se = 0;
    int n = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_TRUE(right[i][3].empty() && right[i][4].empty()) << "row " << i << ": the left leg's angles";
      EXPECT_EQ(right[i][6], "-1") << "row " << i;
      cycles_both = std::max(cycles_both, std::stoi(a[i][5]));
      cycles_right = std::max(cycles_right, std::stoi(right[i][5]));
      if (a[i][1].empty() || right[i][1].empty()) continue;
      se += std::pow(std::stod(right[i][1]) - std::stod(a[i][1]), 2) + std::pow(std::stod(right[i][2]) - std::stod(a[i][2]), 2);
      n += 2;
    }
    EXPECT_GE(cycles_right, 5);
    EXPECT_EQ(cycles_right, cycles_both);
    // The heading comes from the right knee alone rather than from both.
    ASSERT_GT(n, 1000);
    EXPECT_LT(std::sqrt(se / n), 0.5) << "deg RMS, right hip and knee flexion against the five-sensor recording's";
    EXPECT_THAT(r.out, ::testing::HasSubstr("cycles: right " + std::to_string(cycles_right) + ", left - (not worn)"));
    r = run("estimate " + (dir / "right.csv").string() + " --side l --speed 1.0 --height 1.75 --leg-length 0.9 --out " +
            (dir / "e.csv").string());
    EXPECT_EQ(r.code, 1);
    EXPECT_THAT(r.err, ::testing::HasSubstr((dir / "right.csv").string() + ": column 'hip_flexion_l_deg' has no angle "
                                            "in any of its 1200 rows: side l was not recorded (a recording of the "
                                            "other leg only?); --side chooses the side"));
  }
  // 300 flagged samples in one file (while walking, after the standing
  // window): the first 20 warnings and the count, not 300 lines.
  {
    std::string text = slurp(dir / "shank_l.txt");
    size_t at = 0;
    for (int line = 0; line < 902; ++line) {
      at = text.find('\n', at) + 1;
      if (line >= 602) text.replace(text.find('\t', text.find('\t', at) + 1) + 1, 1, "7");  // Quat_q0 7.x: not unit
    }
    std::ofstream(dir / "shank_l.txt", std::ios::trunc) << text;
  }
  r = run("kinematics" + by_packet + " --out " + (dir / "x.csv").string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("bws kinematics: warning: ... and 280 more warnings (300 in all)"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 21) << r.err;
  fs::remove_all(dir);
}

// A gaittoolbox trial folder (rawimu/ exports named by sensor id, imu/ clips
// named by segment) is read as its raw recording, each id's segment found
// from the clips: the angles of the same recording in one file.
TEST(Cli, KinematicsOfAGaittoolboxTrialFolderReadsItsRawRecording) {
  const fs::path dir = fresh_dir("gtb_folder");
  const fs::path imu = dir / "imu.csv";
  ASSERT_EQ(run("simulate --duration 12 --seed 4 --imu-csv " + imu.string() + " --out " + (dir / "s").string()).code, 0);
  const auto table = rows(imu);  // time_s, then w,x,y,z per segment: pelvis, thigh_r, shank_r, thigh_l, shank_l
  const fs::path trial = dir / "trial";
  fs::create_directories(trial / "rawimu");
  fs::create_directories(trial / "imu");
  // Segment order -> the gaittoolbox's sensor names, and ids that say nothing.
  const char* sensors[] = {"Pelvis", "R_UpLeg", "R_LowLeg", "L_UpLeg", "L_LowLeg"};
  const char* ids[] = {"00B4CC05", "00B4CC01", "00B4CC04", "00B4CC02", "00B4CC03"};
  char cell[96];
  for (int k = 0; k < 5; ++k) {
    std::ofstream raw(trial / "rawimu" / (std::string("T-1-000_") + ids[k] + ".txt"));
    std::ofstream clip(trial / "imu" / (std::string("T-1-") + sensors[k] + ".csv"));
    raw << "// Update Rate: 100.0Hz\nPacketCounter,SampleTimeFine,Gyr_X,Gyr_Y,Gyr_Z,Quat_q0,Quat_q1,Quat_q2,Quat_q3\n";
    clip << "// fs=100\nori_1,ori_2,ori_3,ori_4,gyr_1,gyr_2,gyr_3\n";
    for (size_t i = 0; i < table.size(); ++i) {
      const auto& row = table[i];
      std::snprintf(cell, sizeof cell, "%.6f,%.6f,%.6f", std::sin(0.37 * i + 1.3 * k), std::sin(0.37 * i + 1.3 * k + 0.5),
                    std::sin(0.37 * i + 1.3 * k + 1.0));  // distinct per sensor and row
      raw << i << ",," << cell;
      for (int c = 0; c < 4; ++c) raw << ',' << row[1 + 4 * k + c];
      raw << '\n';
      if (i >= 400 && i < 900) clip << row[1 + 4 * k] << ",0,0,0," << cell << '\n';
    }
  }
  const CliResult one = run("kinematics " + imu.string() + " --out " + (dir / "one.csv").string());
  const CliResult folder = run("kinematics " + trial.string() + " --out " + (dir / "folder.csv").string());
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(folder.code, 0) << folder.err;
  EXPECT_THAT(folder.out, ::testing::HasSubstr("gaittoolbox trial T-1: the raw recording; its clip is rows 400..899"));
  const auto a = rows(dir / "one.csv"), b = rows(dir / "folder.csv");
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); i += 23) {
    for (size_t c = 1; c < 7; ++c) {  // flexion angles and cycle numbers
      ASSERT_EQ(a[i][c].empty(), b[i][c].empty()) << "row " << i << " column " << c;
      if (a[i][c].empty()) continue;
      EXPECT_NEAR(std::stod(b[i][c]), std::stod(a[i][c]), 1e-6) << "row " << i << " column " << c;
    }
  }
  // A folder of several trials (the gaittoolbox's own data/ layout): one is
  // named with --trial and reads as it did alone; without it, refused.
  for (const char* sub : {"rawimu", "imu"})
    for (const auto& e : fs::directory_iterator(trial / sub)) {
      std::string name = e.path().filename().string();
      name.replace(0, 3, "T-2");
      fs::copy_file(e.path(), trial / sub / name);
    }
  const CliResult several = run("kinematics " + trial.string() + " --out " + (dir / "x.csv").string());
  EXPECT_EQ(several.code, 1);
  EXPECT_EQ(several.err, "bws kinematics: " + trial.string() + ": holds several gaittoolbox trials (T-1, T-2); name one "
                         "with --trial\n");
  const CliResult named = run("kinematics " + trial.string() + " --trial T-2 --out " + (dir / "named.csv").string());
  ASSERT_EQ(named.code, 0) << named.err;
  EXPECT_EQ(slurp(dir / "named.csv"), slurp(dir / "folder.csv"));
  const CliResult stray = run("kinematics " + imu.string() + " --trial T-2 --out " + (dir / "x.csv").string());
  EXPECT_EQ(stray.code, 2);
  EXPECT_THAT(stray.err, ::testing::HasSubstr("--trial goes with a gaittoolbox trial folder"));
  // A trial of the waist and one leg (neither left sensor's clip nor raw
  // file there) reads as a recording of that leg; a left sensor whose clip
  // is there without its raw file is refused by name, as before.
  fs::remove(trial / "rawimu" / "T-2-000_00B4CC03.txt");  // L_LowLeg's raw file
  const CliResult unmatched = run("kinematics " + trial.string() + " --trial T-2 --out " + (dir / "x.csv").string());
  EXPECT_EQ(unmatched.code, 1);
  EXPECT_THAT(unmatched.err, ::testing::HasSubstr("trial T-2 has no raw file (rawimu/) matching the clip of L_LowLeg"));
  for (const fs::path& f : {trial / "imu" / "T-2-L_LowLeg.csv", trial / "imu" / "T-2-L_UpLeg.csv",
                            trial / "rawimu" / "T-2-000_00B4CC02.txt"})
    ASSERT_TRUE(fs::remove(f)) << f;
  const CliResult right = run("kinematics " + trial.string() + " --trial T-2 --out " + (dir / "right.csv").string());
  ASSERT_EQ(right.code, 0) << right.err;
  EXPECT_THAT(right.err, ::testing::HasSubstr("a recording of the right leg only"));
  const auto r = rows(dir / "right.csv");
  ASSERT_EQ(r.size(), b.size());
  double sq = 0;
  int n = 0;
  for (size_t i = 0; i < r.size(); ++i) {
    EXPECT_EQ(r[i][5], b[i][5]) << "cycle_r, row " << i;
    EXPECT_EQ(r[i][6], "-1") << "cycle_l, row " << i;
    EXPECT_TRUE(r[i][3].empty() && r[i][4].empty()) << "left angles, row " << i;
    if (r[i][1].empty() || b[i][1].empty()) continue;
    for (size_t c : {1, 2}) sq += std::pow(std::stod(r[i][c]) - std::stod(b[i][c]), 2);
    n += 2;
  }
  ASSERT_GT(n, 1000);
  EXPECT_LT(std::sqrt(sq / n), 0.5) << "right flexion, one leg against both (the heading from one knee's axis)";
  // A folder that holds no trial is refused as before, saying what it takes.
  const CliResult plain = run("kinematics " + (dir / "s").string() + " --out " + (dir / "x.csv").string());
  EXPECT_EQ(plain.code, 1);
  EXPECT_THAT(plain.err, ::testing::HasSubstr("is a folder, not a recording (per-sensor files:"));
  fs::remove_all(dir);
}

// A walk without a still stretch of its own calibrates on a standing
// recording in another file (a static trial, OpenSense's placement file),
// even when the walk is expressed in another world frame: joint angles come
// from the sensors' orientations relative to each other only.
TEST(Cli, KinematicsCalibratesOnASeparateStandingRecording) {
  const fs::path dir = fresh_dir("standing");
  const fs::path imu = dir / "imu.csv";
  ASSERT_EQ(run("simulate --duration 12 --seed 5 --imu-csv " + imu.string() + " --out " + (dir / "s").string()).code, 0);
  const CliResult whole = run("kinematics " + imu.string() + " --out " + (dir / "whole.csv").string());
  ASSERT_EQ(whole.code, 0) << whole.err;
  // "calibration window: A:B s (found automatically), ..."
  const std::string first = whole.out.substr(0, whole.out.find('\n'));
  double t0 = 0, t1 = 0;
  ASSERT_EQ(std::sscanf(first.c_str(), "calibration window: %lf:%lf s (found automatically)", &t0, &t1), 2) << first;
  const std::string header = slurp(imu).substr(0, slurp(imu).find('\n') + 1);
  const auto table = rows(imu);
  // The walk from t1 on, every orientation turned into another world frame
  // (70 deg about z, then 10 deg about x); the standing part as it was.
  const Eigen::Quaterniond world(Eigen::AngleAxisd(0.1745, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(1.2217, Eigen::Vector3d::UnitZ()));
  std::ofstream standing(dir / "standing.csv"), walk(dir / "walk.csv"), pose(dir / "pose.csv");
  standing << header;
  walk << header;
  pose << header;
  size_t walk_from = 0;
  for (size_t i = 0; i < table.size(); ++i) {
    const auto& row = table[i];
    const double t = std::stod(row[0]);
    std::string line = row[0];
    for (size_t c = 1; c < row.size(); ++c) line += "," + row[c];
    if (t < t1) {
      standing << line << '\n';
      if (std::fabs(t - 0.5 * (t0 + t1)) < 0.005) pose << line << '\n';  // one frame mid-window
      continue;
    }
    if (walk_from == 0) walk_from = i;
    walk << row[0];
    for (int k = 0; k < 5; ++k) {
      const Eigen::Quaterniond q = world * Eigen::Quaterniond(std::stod(row[1 + 4 * k]), std::stod(row[2 + 4 * k]),
                                                              std::stod(row[3 + 4 * k]), std::stod(row[4 + 4 * k]));
      char cells[128];
      std::snprintf(cells, sizeof cells, ",%.17g,%.17g,%.17g,%.17g", q.w(), q.x(), q.y(), q.z());
      walk << cells;
    }
    walk << '\n';
  }
  standing.close();
  walk.close();
  pose.close();

  // Alone the walk has nothing to calibrate on, and the refusal says what to do.
  CliResult r = run("kinematics " + (dir / "walk.csv").string() + " --out " + (dir / "x.csv").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("walk.csv: no calibration window: no 2 s stretch in which every sensor "
                                          "turns slower than 0.2 rad/s (a walk without one calibrates on a standing "
                                          "recording: --standing)"));

  r = run("kinematics " + (dir / "walk.csv").string() + " --standing " + (dir / "standing.csv").string() + " --out " +
          (dir / "split.csv").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("standing.csv (found automatically), heading from walking direction"));
  // The same angles and cycle numbers as the recording in one file, row for
  // row; within 1e-3 deg, because the heading's walking samples begin one
  // sample later when the walk is a file of its own.
  const auto a = rows(dir / "whole.csv"), b = rows(dir / "split.csv");
  ASSERT_EQ(b.size(), a.size() - walk_from);
  double worst = 0;
  for (size_t i = 0; i < b.size(); ++i) {
    const auto& ra = a[walk_from + i];
    for (size_t c : {1, 2, 3, 4, 7, 8, 9, 10, 11, 12, 13, 14}) {
      ASSERT_EQ(ra[c].empty(), b[i][c].empty()) << "row " << i << " column " << c;
      if (!ra[c].empty()) worst = std::max(worst, std::fabs(std::stod(b[i][c]) - std::stod(ra[c])));
    }
    for (size_t c : {5, 6}) EXPECT_EQ(b[i][c], ra[c]) << "row " << i << " column " << c;
  }
  EXPECT_LT(worst, 1e-3);

  // One frame of the standing pose: read, used, and said to be unchecked.
  r = run("kinematics " + (dir / "walk.csv").string() + " --standing " + (dir / "pose.csv").string() + " --out " +
          (dir / "pose_angles.csv").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("pose.csv (1 frame, "));
  EXPECT_THAT(r.err, ::testing::HasSubstr("pose.csv: the standing pose is one frame: whether the subject stood still "
                                          "cannot be checked"));
  const auto p = rows(dir / "pose_angles.csv");
  ASSERT_EQ(p.size(), b.size());
  for (size_t i = 0; i < p.size(); i += 50) {
    for (size_t c : {1, 2, 3, 4}) {
      if (p[i][c].empty()) continue;
      EXPECT_NEAR(std::stod(p[i][c]), std::stod(b[i][c]), 2.0) << "row " << i;
    }
  }

  // A window outside the standing recording is refused naming that recording.
  r = run("kinematics " + (dir / "walk.csv").string() + " --standing " + (dir / "walk.csv").string() +
          " --calibration-window 0:1 --out " + (dir / "x.csv").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("walk.csv: calibration window [0.000, 1.000) s lies outside the recording"));
  // Mixed forms are usage errors.
  r = run("kinematics " + imu.string() + " --standing-pelvis " + imu.string() + " --out " + (dir / "x.csv").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, ::testing::HasSubstr("--standing-pelvis ... go with the per-sensor files; with FILE, give --standing"));
  fs::remove_all(dir);
}

// A device, a pipe or a folder named as an input: refused at once. /dev/zero
// as a model, a subject or a manifest's recorded model was read (or hashed)
// forever, and SIGTERM did not end it.
TEST(Cli, InputsThatAreNotRegularFilesAreRefusedByName) {
  const std::string subject = (fs::path(std::getenv("BWS_SOURCE_DIR")) / "protocols/subjects/sim-hemi-01.json").string();
  const std::string protocol = (fs::path(std::getenv("BWS_SOURCE_DIR")) / "protocols/vcha_study.lua").string();
  struct Case {
    std::string command, message;
  };
  const Case cases[] = {
      {"kinematics /dev/zero --out /tmp/x.csv", "bws kinematics: /dev/zero: not a regular file (a device or a pipe)"},
      {"run " + protocol + " --sim --subject /dev/zero", "bws run: /dev/zero: subject file: not a regular file"},
      {"check /dev/null", "bws check: file /dev/null: not a regular file"},
      {"estimate /dev/zero --speed 1 --height 1.7 --leg-length 0.9 --out /tmp/x.csv",
       "bws estimate: /dev/zero: not a regular file"},
      {"eval /dev/zero /dev/zero", "bws eval: model file /dev/zero: not a regular file"},
      {"run " + protocol + " --sim --subject " + subject + " --device /tmp", "/tmp: device config: is a folder, not a file"},
  };
  for (const Case& c : cases) {
    const CliResult r = run(c.command);
    EXPECT_EQ(r.code, 1) << c.command;
    EXPECT_THAT(r.err, ::testing::HasSubstr(c.message)) << c.command;
  }
  // A session whose manifest names /dev/zero as its model.
  const fs::path dir = fresh_dir("devzero");
  const CliResult sim = run("simulate --duration 6 --out " + dir.string());
  ASSERT_EQ(sim.code, 0) << sim.err;
  const fs::path session = last_line(sim.out);
  std::string manifest = slurp(session / "manifest.json");
  const size_t at = manifest.find("\"path\": \"", manifest.find("\"model\""));
  ASSERT_NE(at, std::string::npos);
  const size_t from = at + 9, to = manifest.find('"', from);
  manifest.replace(from, to - from, "/dev/zero");
  std::ofstream(session / "manifest.json") << manifest;
  CliResult r = run("replay " + session.string() + " --out " + (dir / "r").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("manifest.json: the recorded model /dev/zero: not a regular file"));
  r = run("sessions verify " + session.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out + r.err, ::testing::HasSubstr("model /dev/zero is not a regular file"));
  fs::remove_all(dir);
}

// `bws simulate --realtime` (the console's and the monitor's live session)
// takes the control thread's priority as `bws run` does, and records the
// scheduling it ran under; a batch simulation refuses a priority.
TEST(Cli, SimulateTakesARealTimePriorityWithRealtimeOnly) {
  const fs::path dir = fresh_dir("simulate_rt_priority");
  const std::string head = "simulate --stand 1.5 --duration 2 --no-estimation --out " + dir.string();
  CliResult r = run(head + " --rt-priority 20");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, ::testing::HasSubstr("simulate: --rt-priority 20 goes with --realtime: a batch session runs as fast as possible"));
  r = run(head + " --realtime --rt-priority 99");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, ::testing::HasSubstr("simulate: --rt-priority must be 0 (as started) or 1-98, got 99"));
  // As started: this test runs SCHED_OTHER.
  r = run(head + " --realtime");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json manifest = nlohmann::json::parse(slurp(fs::path(last_line(r.out)) / "manifest.json"));
  ASSERT_TRUE(manifest.contains("scheduling"));
  EXPECT_THAT(manifest["scheduling"].get<std::string>(), ::testing::StartsWith("SCHED_OTHER"));
  // A batch simulation has no deadlines to record the scheduling of.
  r = run(head);
  ASSERT_EQ(r.code, 0) << r.err;
  manifest = nlohmann::json::parse(slurp(fs::path(last_line(r.out)) / "manifest.json"));
  EXPECT_FALSE(manifest.contains("scheduling"));
  if (!bws::test::sched_fifo_permitted()) {
    std::printf("SCHED_FIFO is not permitted here: the --rt-priority 10 run is left out\n");
    return;
  }
  r = run(head + " --realtime --rt-priority 10");
  ASSERT_EQ(r.code, 0) << r.err;
  manifest = nlohmann::json::parse(slurp(fs::path(last_line(r.out)) / "manifest.json"));
  EXPECT_EQ(manifest["scheduling"], "SCHED_FIFO 10");
}
