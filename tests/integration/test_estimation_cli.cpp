// The estimation commands end to end: a cohort, a model trained on it, its
// evaluation, and `bws estimate` on angles that `bws kinematics` computed from
// a simulated session, with the fixed output interface and matching cycles.
#include "cli_runner.hpp"
#include "core/sha256.hpp"
#include "datasets/gaittoolbox_writer.hpp"

#include <nlohmann/json.hpp>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <vector>

using namespace bws_cli;

namespace {

std::vector<std::vector<std::string>> read_rows(const fs::path& p, std::vector<std::string>& header) {
  std::ifstream f(p);
  std::string line;
  std::vector<std::vector<std::string>> rows;
  auto split = [](const std::string& s) {
    std::vector<std::string> v;
    std::stringstream ss(s);
    std::string c;
    while (std::getline(ss, c, ',')) v.push_back(c);
    if (!s.empty() && s.back() == ',') v.emplace_back();
    return v;
  };
  std::getline(f, line);
  header = split(line);
  while (std::getline(f, line)) rows.push_back(split(line));
  return rows;
}

size_t col(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  EXPECT_NE(it, header.end()) << name;
  return static_cast<size_t>(it - header.begin());
}

class EstimationCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fresh_dir("estimation");
    const CliResult c = run("dataset cohort --healthy 3 --speeds 0.8,1.2 --cycles 12 --seed 3 --out " +
                            (dir_ / "d.bwsds").string());
    ASSERT_EQ(c.code, 0) << c.err;
    const CliResult t = run("train " + (dir_ / "d.bwsds").string() + " --epochs 3 --units 16 --out " +
                            (dir_ / "m.bwsm").string());
    ASSERT_EQ(t.code, 0) << t.err;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path dir_;
};
fs::path EstimationCli::dir_;

}  // namespace

TEST_F(EstimationCli, DatasetInfoAndEvalReportBothPredictors) {
  const CliResult info = run("dataset info " + (dir_ / "d.bwsds").string());
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("72 cycle pairs, 3 subjects"), std::string::npos) << info.out;
  const CliResult e = run("eval " + (dir_ / "m.bwsm").string() + " " + (dir_ / "d.bwsds").string());
  ASSERT_EQ(e.code, 0) << e.err;
  // Scored on the held-out subject only, against the template stored with the model.
  EXPECT_NE(e.out.find("held-out test subjects"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("template"), std::string::npos) << e.out;
}

TEST_F(EstimationCli, EvalComparesWithALinearBaselineFittedOnOtherSubjectsOnly) {
  const std::string model = (dir_ / "m.bwsm").string(), data = (dir_ / "d.bwsds").string();
  // On the model's own dataset: fitted on its training subjects, scored on the held-out one.
  const CliResult e = run("eval " + model + " " + data + " --linear-baseline " + data);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.out.find("held-out test subjects of the training dataset — linear (ridge) baseline"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("paired per cycle, LSTM vs linear (24 cycles)"), std::string::npos) << e.out;
  // Another dataset whose subject ids include the scored subject is refused, naming it.
  const fs::path other = dir_ / "other.bwsds";
  ASSERT_EQ(run("dataset cohort --healthy 3 --speeds 1.0 --cycles 9 --seed 4 --out " + other.string()).code, 0);
  const CliResult bad = run("eval " + model + " " + data + " --linear-baseline " + other.string());
  EXPECT_EQ(bad.code, 1) << bad.out;
  EXPECT_NE(bad.err.find(other.string() + ": subject "), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("is also among the scored pairs"), std::string::npos) << bad.err;
}

// Options outside the range where training means something, and a dataset
// too small for the split by subject: refused before any epoch (they used to
// diverge, or report a validation RMSE of nan, and write a model anyway).
TEST_F(EstimationCli, TrainRefusesMeaninglessOptionsAndADatasetTooSmallToSplit) {
  const std::string head = "train " + (dir_ / "d.bwsds").string() + " --epochs 1 --out " + (dir_ / "x.bwsm").string();
  const std::pair<const char*, const char*> bad[] = {
      {" --momentum 5", "train: --momentum must be in [0, 0.999], got 5"},
      {" --l2 -1000", "train: --l2 must be in [0, 1], got -1000"},
      {" --init-sd -1", "train: --init-sd must be in [1e-06, 10], got -1"},
      {" --patience -1", "train: --patience must be >= 0 (0 = off), got -1"},
      {" --threads 0", "train: --threads must be 1..256, got 0"},
  };
  for (const auto& [option, message] : bad) {
    const CliResult r = run(head + option);
    EXPECT_EQ(r.code, 2) << option;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "x.bwsm"));
  const fs::path one = dir_ / "one.bwsds";
  ASSERT_EQ(run("dataset cohort --healthy 1 --lovett-iii 0 --lovett-iv 0 --cycles 3 --speeds 1.0 --out " + one.string()).code, 0);
  const CliResult r = run("train " + one.string() + " --epochs 1 --out " + (dir_ / "x.bwsm").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(one.string() + ": 1 subject(s): the 70/15/15 split by subject leaves no validation subject"),
            std::string::npos)
      << r.err;
}

TEST_F(EstimationCli, EstimateFollowsTheKinematicsCycles) {
  const fs::path imu = dir_ / "imu.csv", angles = dir_ / "angles.csv", out = dir_ / "com.csv";
  const CliResult sim = run("simulate --duration 25 --no-estimation --seed 4 --imu-csv " + imu.string() +
                            " --out " + (dir_ / "sessions").string());
  ASSERT_EQ(sim.code, 0) << sim.err;
  const CliResult kin = run("kinematics " + imu.string() + " --out " + angles.string());
  ASSERT_EQ(kin.code, 0) << kin.err;
  const CliResult est = run("estimate " + angles.string() + " --side l --speed 1.0 --height 1.70 --leg-length 0.901 --model " +
                            (dir_ / "m.bwsm").string() + " --out " + out.string());
  ASSERT_EQ(est.code, 0) << est.err;

  std::vector<std::string> kh, eh;
  const auto krows = read_rows(angles, kh);
  const auto erows = read_rows(out, eh);
  ASSERT_EQ(eh, (std::vector<std::string>{"time_s", "cycle", "com_height_m"}));
  ASSERT_GT(erows.size(), 1000u);
  // Every output row is an input row from cycle 1 on, with the same cycle number.
  std::map<std::string, std::string> cycle_at;
  const size_t kt = col(kh, "time_s"), kc = col(kh, "cycle_l");
  for (const auto& r : krows) cycle_at[r[kt]] = r[kc];
  size_t from_cycle_1 = 0;
  for (const auto& r : krows) from_cycle_1 += std::stoi(r[kc]) >= 1 ? 1 : 0;
  EXPECT_EQ(erows.size(), from_cycle_1);
  for (const auto& r : erows) {
    ASSERT_EQ(r.size(), 3u);
    const auto it = cycle_at.find(r[0]);
    ASSERT_NE(it, cycle_at.end()) << r[0];
    EXPECT_EQ(r[1], it->second) << "t=" << r[0];
    const double h = std::stod(r[2]);
    EXPECT_GT(h, 0.7);  // a mid-hip height for a 1.70 m subject
    EXPECT_LT(h, 1.1);
  }
}

// The same angles as an OpenSim .mot (the SIMM layout of OpenSim's gait2392
// examples: no inDegrees line, knee flexion negative) give the same output
// byte for byte, and say how they were read; `bws export --mot` of a session
// is read as it is written.
TEST_F(EstimationCli, EstimateReadsOpenSimMotionFilesAsTheSameAngles) {
  const fs::path imu = dir_ / "mot_imu.csv", angles = dir_ / "mot_angles.csv", mot = dir_ / "angles.mot";
  const fs::path sessions = dir_ / "mot_sessions";
  const CliResult sim = run("simulate --duration 20 --no-estimation --seed 5 --imu-csv " + imu.string() + " --out " +
                            sessions.string());
  ASSERT_EQ(sim.code, 0) << sim.err;
  ASSERT_EQ(run("kinematics " + imu.string() + " --out " + angles.string()).code, 0);
  std::vector<std::string> kh;
  const auto krows = read_rows(angles, kh);
  const size_t t = col(kh, "time_s"), hip = col(kh, "hip_flexion_l_deg"), knee = col(kh, "knee_flexion_l_deg");
  {
    std::ofstream m(mot);
    m << "walk\nnRows=" << krows.size() << "\nnColumns=3\n# SIMM Motion File Header:\nendheader\n"
      << "time\thip_flexion_l\tknee_angle_l\n";
    for (const auto& r : krows) {
      if (r[hip].empty() || r[knee].empty()) continue;  // .mot has no empty cell; the CSV's are none here
      m << "  " << r[t] << "\t" << r[hip] << "\t" << (r[knee][0] == '-' ? r[knee].substr(1) : "-" + r[knee]) << "\n";
    }
  }
  const std::string tail = " --side l --speed 1.0 --height 1.70 --leg-length 0.901 --model " + (dir_ / "m.bwsm").string();
  const CliResult from_csv = run("estimate " + angles.string() + tail + " --out " + (dir_ / "from_csv.csv").string());
  ASSERT_EQ(from_csv.code, 0) << from_csv.err;
  const CliResult from_mot = run("estimate " + mot.string() + tail + " --out " + (dir_ / "from_mot.csv").string());
  ASSERT_EQ(from_mot.code, 0) << from_mot.err;
  EXPECT_EQ(slurp(dir_ / "from_mot.csv"), slurp(dir_ / "from_csv.csv"));
  EXPECT_NE(from_mot.err.find(mot.string() + ": no inDegrees line; hip_flexion_l and knee_angle_l reach "), std::string::npos)
      << from_mot.err;
  EXPECT_NE(from_mot.err.find(mot.string() + ": knee_angle_l lies within "), std::string::npos) << from_mot.err;
  EXPECT_NE(from_mot.err.find("flexion negative, as in OpenSim's gait2392 family of models; negated to flexion positive"),
            std::string::npos)
      << from_mot.err;
  EXPECT_EQ(from_csv.err.find("inDegrees"), std::string::npos) << from_csv.err;

  fs::path session;
  for (const auto& e : fs::directory_iterator(sessions)) session = e.path();
  const fs::path exported = dir_ / "exported.mot";
  ASSERT_EQ(run("export " + session.string() + " --mot --out " + exported.string()).code, 0);
  const CliResult from_export = run("estimate " + exported.string() + tail + " --out " + (dir_ / "from_export.csv").string());
  ASSERT_EQ(from_export.code, 0) << from_export.err;
  EXPECT_EQ(from_export.err.find("negated"), std::string::npos) << "bws writes flexion positive: " << from_export.err;
  std::vector<std::string> eh;
  EXPECT_GT(read_rows(dir_ / "from_export.csv", eh).size(), 1000u);
  EXPECT_EQ(eh, (std::vector<std::string>{"time_s", "cycle", "com_height_m"}));
}

// The same angles as a lab exports them from Vicon Nexus (a CSV with a
// Devices and a Model Outputs section, the Plug-in Gait outputs under a
// subject prefix, Windows line ends): `bws estimate` writes the same bytes
// as from the `bws kinematics` CSV they came from.
TEST_F(EstimationCli, EstimateReadsAViconNexusExportAsTheSameAngles) {
  const fs::path imu = dir_ / "nexus_imu.csv", angles = dir_ / "nexus_angles.csv", nexus = dir_ / "Walk01.csv";
  const CliResult sim = run("simulate --duration 20 --no-estimation --seed 6 --imu-csv " + imu.string() + " --out " +
                            (dir_ / "nexus_sessions").string());
  ASSERT_EQ(sim.code, 0) << sim.err;
  ASSERT_EQ(run("kinematics " + imu.string() + " --out " + angles.string()).code, 0);
  std::vector<std::string> kh;
  const auto krows = read_rows(angles, kh);
  const size_t t = col(kh, "time_s"), hip = col(kh, "hip_flexion_l_deg"), knee = col(kh, "knee_flexion_l_deg");
  {
    std::ofstream x(nexus, std::ios::binary);
    x << "Devices\r\n1000\r\n,,Force Plate 1 - Force,,\r\nFrame,Sub Frame,Fx,Fy,Fz\r\n,,N,N,N\r\n1,0,0,0,700\r\n\r\n"
      << "Model Outputs\r\n100\r\n,,Pat07:LHipAngles,,,Pat07:LKneeAngles,,\r\nFrame,Sub Frame,X,Y,Z,X,Y,Z\r\n"
      << ",,deg,deg,deg,deg,deg,deg\r\n";
    for (const auto& r : krows) {
      const long frame = std::lround(std::stod(r[t]) * 100.0) + 1;
      ASSERT_EQ(static_cast<double>(frame - 1) / 100.0, std::stod(r[t])) << "the kinematics output is on the 100 Hz grid";
      x << frame << ",0," << r[hip] << ",1.5,-2," << r[knee] << ",0.5,3\r\n";
    }
  }
  const std::string tail = " --side l --speed 1.0 --height 1.70 --leg-length 0.901 --model " + (dir_ / "m.bwsm").string();
  const CliResult from_csv = run("estimate " + angles.string() + tail + " --out " + (dir_ / "nexus_from_csv.csv").string());
  ASSERT_EQ(from_csv.code, 0) << from_csv.err;
  const CliResult from_nexus = run("estimate " + nexus.string() + tail + " --out " + (dir_ / "from_nexus.csv").string());
  ASSERT_EQ(from_nexus.code, 0) << from_nexus.err;
  EXPECT_EQ(slurp(dir_ / "from_nexus.csv"), slurp(dir_ / "nexus_from_csv.csv"));
  // The right side is not in the file: refused by name, with what is there.
  const CliResult right = run("estimate " + nexus.string() + " --side r --speed 1.0 --height 1.70 --leg-length 0.901 "
                              "--model " + (dir_ / "m.bwsm").string() + " --out " + (dir_ / "r.csv").string());
  EXPECT_EQ(right.code, 1);
  EXPECT_NE(right.err.find(nexus.string() + ":10: no Plug-in Gait angles RHipAngles and RKneeAngles among its 2 model "
                                            "outputs (Pat07:LHipAngles,Pat07:LKneeAngles)"),
            std::string::npos)
      << right.err;
  // Joint angles are what `bws kinematics` computes: given one, it says where the file goes.
  const CliResult kin = run("kinematics " + nexus.string() + " --out " + (dir_ / "k.csv").string());
  EXPECT_EQ(kin.code, 1);
  EXPECT_EQ(kin.err, "bws kinematics: " + nexus.string() +
                         ": a Vicon Nexus export of motion capture, not IMU orientations; its Plug-in Gait joint angles "
                         "go to `bws estimate` or `bws dataset from-kinematics` as they are\n");
}

// --reference-point picks the height of a C3D or Nexus reference; an unknown
// one is a usage error before any file is read.
TEST_F(EstimationCli, AnUnknownReferencePointIsAUsageError) {
  const CliResult r = run("dataset from-kinematics a.csv --reference r.csv --height 1.7 --leg-length 0.9 --speed 1.0 "
                          "--reference-point knee --out " + (dir_ / "x.bwsds").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("dataset from-kinematics: --reference-point must be com, hjc or pelvis, got 'knee'"),
            std::string::npos)
      << r.err;
}

// A session cut off by a crash can end inside a csv/ row: `dataset
// from-session` leaves that row out, says so, and pairs the cycles before it
// as it does for the whole file (one cycle fewer at most). The same row cut
// with its newline is damage inside the file: refused, naming the line.
TEST_F(EstimationCli, DatasetFromSessionReadsASessionCutOffInsideACsvRow) {
  const fs::path sessions = dir_ / "cut_sessions";
  const CliResult sim = run("simulate --duration 30 --seed 3 --out " + sessions.string());
  ASSERT_EQ(sim.code, 0) << sim.err;
  const fs::path session = last_line(sim.out);
  const CliResult whole = run("dataset from-session " + session.string() + " --out " + (dir_ / "whole.bwsds").string());
  ASSERT_EQ(whole.code, 0) << whole.err;
  const fs::path joints = session / "csv" / "BWS_JOINTS.csv";
  std::string text = slurp(joints);
  const size_t rows = static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
  text.resize(text.size() - 37);  // inside the last row
  std::ofstream(joints, std::ios::binary | std::ios::trunc) << text;
  const CliResult cut = run("dataset from-session " + session.string() + " --out " + (dir_ / "cut.bwsds").string());
  ASSERT_EQ(cut.code, 0) << cut.err;
  EXPECT_NE(cut.err.find("bws dataset from-session: warning: " + joints.string() + ":" + std::to_string(rows) +
                         ": the file ends inside this row (no newline, fewer cells than the rows before: cut off?); "
                         "row left out"),
            std::string::npos)
      << cut.err;
  const auto pairs = [](const std::string& out) { return std::stoi(out.substr(0, out.find(' '))); };
  EXPECT_GE(pairs(cut.out), pairs(whole.out) - 1) << cut.out << whole.out;
  EXPECT_GT(pairs(cut.out), 10);
  std::ofstream(joints, std::ios::binary | std::ios::app) << "\n";
  const CliResult damaged = run("dataset from-session " + session.string() + " --out " + (dir_ / "x.bwsds").string());
  EXPECT_EQ(damaged.code, 1);
  EXPECT_NE(damaged.err.find(joints.string() + ":" + std::to_string(rows) + ": row has "), std::string::npos) << damaged.err;
}

// A gaittoolbox trial folder (Vicon segment orientations and the pelvis
// point, here written from the walker) becomes a dataset from the command
// line, with the body and speed estimated, and a model adapts to it.
TEST_F(EstimationCli, DatasetFromGaittoolboxEstimatesTheBodyAndFeedsAdapt) {
  const fs::path trial_dir = dir_ / "gtb";
  bws::subject::WalkerConfig cfg;
  cfg.stand_s = 1.0;
  bws::test::write_gaittoolbox_walk(trial_dir.string(), "S07-Trial-Walk-2", cfg, 8, 2500);
  const std::string out = (dir_ / "gtb.bwsds").string();
  CliResult r = run("dataset from-gaittoolbox " + trial_dir.string() + " --subject 7 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("side r: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("side l: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("PELV_3 +0.094 m above the hip joint centres"), std::string::npos) << r.out;
  const CliResult info = run("dataset info " + out);
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("\"sides\":["), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("\"trial\":\"S07-Trial-Walk-2\""), std::string::npos) << info.out;
  // One side: that side's header as it is.
  r = run("dataset from-gaittoolbox " + trial_dir.string() + " --side l --out " + (dir_ / "gtb_l.bwsds").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("side r: "), std::string::npos) << r.out;
  EXPECT_NE(run("dataset info " + (dir_ / "gtb_l.bwsds").string()).out.find("\"side\":\"l\""), std::string::npos);
  r = run("adapt " + (dir_ / "m.bwsm").string() + " " + out + " --out " + (dir_ / "gtb.bwsm").string());
  EXPECT_EQ(r.code, 0) << r.err;
  // Refusals by name.
  r = run("dataset from-gaittoolbox " + trial_dir.string() + " --side both-ways --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--side must be r, l or both, got 'both-ways'"), std::string::npos) << r.err;
  r = run("dataset from-gaittoolbox " + trial_dir.string() + " --trial S01 --out " + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(trial_dir.string() + ": no gaittoolbox trial 'S01' (trials: S07-Trial-Walk-2)"), std::string::npos)
      << r.err;
  r = run("dataset from-gaittoolbox " + (dir_ / "nowhere").string() + " --out " + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("nowhere: not a folder"), std::string::npos) << r.err;
}

TEST_F(EstimationCli, EstimateRefusesBadInputNamingTheFile) {
  const fs::path bad = dir_ / "bad.csv";
  std::ofstream(bad) << "time_s,hip_deg\n0,1\n0.01,2\n";
  CliResult r = run("estimate " + bad.string() + " --speed 1 --height 1.7 --leg-length 0.9 --model " +
                    (dir_ / "m.bwsm").string() + " --out " + (dir_ / "x.csv").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bws estimate: " + bad.string() +
                       ": needs columns time_s,hip_flexion_deg,knee_flexion_deg (or the `bws kinematics` columns "
                       "hip_flexion_r_deg,knee_flexion_r_deg, or an OpenSim .mot with time,hip_flexion_r,knee_angle_r)\n");
  std::ofstream(bad) << "time_s,hip_flexion_deg,knee_flexion_deg\n0,1,2\n0.01,2,3\n0.005,2,3\n";
  r = run("estimate " + bad.string() + " --speed 1 --height 1.7 --leg-length 0.9 --model " +
          (dir_ / "m.bwsm").string() + " --out " + (dir_ / "x.csv").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("not increasing"), std::string::npos) << r.err;
  std::ofstream(bad) << "time_s,hip_flexion_deg,knee_flexion_deg\n0,1,2\n0.04,2,3\n0.08,2,3\n";
  r = run("estimate " + bad.string() + " --speed 1 --height 1.7 --leg-length 0.9 --model " +
          (dir_ / "m.bwsm").string() + " --out " + (dir_ / "x.csv").string());
  EXPECT_EQ(r.err, "bws estimate: " + bad.string() + ": sampling rate 25.0 Hz is below the 50 Hz the segmentation needs\n");
  std::ofstream(bad) << "time_s,hip_flexion_deg,hip_flexion_deg,knee_flexion_deg\n0,1,2,3\n";
  r = run("estimate " + bad.string() + " --speed 1 --height 1.7 --leg-length 0.9 --model " +
          (dir_ / "m.bwsm").string() + " --out " + (dir_ / "x.csv").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bws estimate: " + bad.string() + ":1: column 'hip_flexion_deg' appears twice in the header\n");
  // An infinite time passes the ordering check and an angle of 3.6e5 degrees
  // gave CoM heights of -40 km: both refused where they are.
  std::ofstream(bad) << "time_s,hip_flexion_deg,knee_flexion_deg\n0,1,2\n0.01,2,3\ninf,2,3\n";
  r = run("estimate " + bad.string() + " --speed 1 --height 1.7 --leg-length 0.9 --model " +
          (dir_ / "m.bwsm").string() + " --out " + (dir_ / "x.csv").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bws estimate: " + bad.string() + ":4: column 'time_s': 'inf' is not a finite number\n");
  std::ofstream(bad) << "time_s,hip_flexion_deg,knee_flexion_deg\n0,1,2\n0.01,362500,3\n0.02,2,3\n";
  r = run("estimate " + bad.string() + " --speed 1 --height 1.7 --leg-length 0.9 --model " +
          (dir_ / "m.bwsm").string() + " --out " + (dir_ / "x.csv").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bws estimate: " + bad.string() +
                       ":3: column 'hip_flexion_deg': 362500 is not a joint angle in degrees (outside -180..180)\n");
  // A model whose output normalisation was edited (and the file re-summed:
  // the checksum is no signature) predicts CoM heights of 1e30 m: refused.
  {
    const std::string m = slurp(dir_ / "m.bwsm");
    uint32_t json_len = 0;
    std::memcpy(&json_len, m.data() + 12, 4);
    nlohmann::json header = nlohmann::json::parse(m.substr(16, json_len));
    header["normalisation"]["out_mean"] = {1e30};
    const std::string j = header.dump(1);
    std::string edited = m.substr(0, 12);
    const uint32_t len = static_cast<uint32_t>(j.size());
    edited.append(reinterpret_cast<const char*>(&len), 4);
    edited += j;
    edited += m.substr(16 + json_len, m.size() - 16 - json_len - 32);
    const bws::Sha256Digest d = bws::sha256(edited.data(), edited.size());
    edited.append(reinterpret_cast<const char*>(d.data()), d.size());
    std::ofstream(dir_ / "edited.bwsm", std::ios::binary) << edited;
  }
  const fs::path walk = dir_ / "walk.csv";
  {
    std::ofstream w(walk);
    w << "time_s,hip_flexion_deg,knee_flexion_deg\n";
    for (int i = 0; i < 600; ++i) {
      const double t = i * 0.01, phase = 2 * M_PI * t / 1.1;
      w << t << ',' << 10 + 20 * std::sin(phase) << ',' << 30 + 30 * std::sin(phase - 1.0) << '\n';
    }
  }
  r = run("estimate " + walk.string() + " --speed 1 --height 1.7 --leg-length 0.9 --model " +
          (dir_ / "edited.bwsm").string() + " --out " + (dir_ / "x.csv").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(": cycle 1: model " + (dir_ / "edited.bwsm").string() +
                       " predicts a CoM height of 1e+30 body heights at point 0, outside the plausible 0.35..0.75; "
                       "the model does not fit this input"),
            std::string::npos)
      << r.err;
  r = run("estimate " + walk.string() + " --speed 1 --height 1.7 --leg-length 0.9 --model " +
          (dir_ / "m.bwsm").string() + " --out " + (dir_ / "x.csv").string());
  EXPECT_EQ(r.code, 0) << "the same walk with the model as trained: " << r.err;
  r = run("estimate " + bad.string() + " --speed 1 --height 1.7 --leg-length 0.9 --model /nonexistent.bwsm --out x.csv");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent.bwsm"), std::string::npos) << r.err;
}

// bws adapt: a curve adaptation on the model's own dataset, recorded with the
// base model's and the dataset's SHA-256; refusals name the value or file.
TEST_F(EstimationCli, AdaptWritesARecordedAdaptationAndRefusesBadInput) {
  const std::string m = (dir_ / "m.bwsm").string(), d = (dir_ / "d.bwsds").string(), out = (dir_ / "a.bwsm").string();
  CliResult r = run("adapt " + m + " " + d + " --mode curve --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("adapted on 72 pairs (curve): mean correction "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(in-sample: score on other cycles)"), std::string::npos) << r.out;
  std::ifstream f(out, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 16u);
  EXPECT_EQ(bytes[8], 2);  // a curve needs the skip path: version 2
  EXPECT_NE(bytes.find("\"adaptations\""), std::string::npos);
  EXPECT_NE(bytes.find("\"base_model_sha256\""), std::string::npos);
  EXPECT_NE(bytes.find("\"dataset_sha256\""), std::string::npos);
  // The reports name a model with a skip path for what it is.
  const CliResult e = run("eval " + out + " " + d);
  EXPECT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.out.find("held-out test subjects of the training dataset — LSTM + linear skip"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("paired per cycle, LSTM + linear skip vs template"), std::string::npos) << e.out;

  r = run("adapt " + m + " " + d + " --mode shift --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("adapt: --mode must be offset or curve, got 'shift'"), std::string::npos) << r.err;
  r = run("adapt " + m + " " + d);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("adapt: --out ADAPTED.bwsm is required"), std::string::npos) << r.err;
  r = run("adapt " + m + " /nonexistent.bwsds --out " + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent.bwsds"), std::string::npos) << r.err;
}
