// `bws simulate --lift`, `bws identify` and their bad input, driven as a user
// drives them: the lift session's manifest figures, the identification's
// gains file feeding a session, and one-line errors that name what is wrong.
#include "cli_runner.hpp"

#include <nlohmann/json.hpp>

using namespace bws_cli;

namespace {

nlohmann::json manifest(const std::string& stdout_text) {
  return nlohmann::json::parse(slurp(fs::path(last_line(stdout_text)) / "manifest.json"));
}

}  // namespace

TEST(LiftCli, ConstantBwsSessionHoldsTheSupportAndRecordsTheLiftChannels) {
  const fs::path out = fresh_dir("lift_cli_constant");
  const CliResult r = run("simulate --lift constant --support-ratio 0.4 --profile hemiplegic --duration 12 --out " +
                          out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json m = manifest(r.out);
  const auto& lift = m["lift"];
  EXPECT_EQ(lift["strategy"], "constant");
  EXPECT_EQ(lift["final_safety_state"], "normal");
  EXPECT_EQ(lift["plans"], 1);  // the pretension move
  // Body weight 70 kg x 9.81: the force error stays within a few per cent (docs/lift-session.md).
  EXPECT_LT(lift["true_force_error_rms_pct_bw"].get<double>(), 4.0);
  EXPECT_GT(lift["min_harness_force_walking_n"].get<double>(), 0.5 * 0.4 * 70 * 9.81);
  const fs::path csv = fs::path(last_line(r.out)) / "csv";
  for (const char* ch : {"BWS_LIFT_CMD", "BWS_LIFT_STATE", "BWS_FORCE", "BWS_LIFT_PLAN", "BWS_SAFETY", "BWS_LOOP"})
    EXPECT_TRUE(fs::exists(csv / (std::string(ch) + ".csv"))) << ch;
}

TEST(LiftCli, AFaultHoldsTheLiftAndIsRecordedWithItsCause) {
  const fs::path out = fresh_dir("lift_cli_fault");
  const CliResult r = run("simulate --lift constant --support-ratio 0.4 --duration 8 --fault load_cell_stuck@5 --out " +
                          out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json m = manifest(r.out);
  EXPECT_EQ(m["lift"]["final_safety_state"], "hold");
  EXPECT_LE(m["lift"]["lift_drop_after_fault_mm"].get<double>(), 10.0);
  const std::string safety = slurp(fs::path(last_line(r.out)) / "csv" / "BWS_SAFETY.csv");
  EXPECT_NE(safety.find("load cell stuck at"), std::string::npos);
}

TEST(LiftCli, AnImuDropoutSilencesTheSensorsForTheWholeSensingSide) {
  // Not only the supervisor's view: BWS_IMU records every sample after the
  // fault as dropped, so the log, its replay and the monitor show the dropout.
  const fs::path out = fresh_dir("lift_cli_imu_dropout");
  const CliResult r = run("simulate --lift constant --duration 8 --fault imu_dropout@5 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json m = manifest(r.out);
  EXPECT_EQ(m["lift"]["final_safety_state"], "degrade");
  // Columns: utime_us, ..., status (16th: 1 = STATUS_DROPPED).
  int before_ok = 0, before_dropped = 0, after_ok = 0, after_dropped = 0;
  for (const auto& row : rows(fs::path(last_line(r.out)) / "csv" / "BWS_IMU.csv")) {
    ASSERT_EQ(row.size(), 16u);
    const bool dropped = row[15] == "1";
    // The fault is applied at the tick of 5 s: the sample at 5.000 s is still measured.
    if (std::stoll(row[0]) <= 5000000) (dropped ? before_dropped : before_ok)++;
    else (dropped ? after_dropped : after_ok)++;
  }
  EXPECT_EQ(before_dropped, 0);
  EXPECT_EQ(before_ok, 5 * 501);  // five sensors, 0 .. 5.00 s at 100 Hz
  EXPECT_EQ(after_ok, 0);
  EXPECT_EQ(after_dropped, 5 * 299);
  const std::string safety = slurp(fs::path(last_line(r.out)) / "csv" / "BWS_SAFETY.csv");
  EXPECT_NE(safety.find("IMU pelvis stale for 51 ms"), std::string::npos);
}

TEST(LiftCli, IdentifiedGainsFeedASession) {
  const fs::path out = fresh_dir("lift_cli_identify");
  const std::string gains = (out / "gains.json").string();
  CliResult r = run("identify --sim --out " + gains);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json g = nlohmann::json::parse(slurp(gains));
  // The reference plant's harness is 8000 N/m, 400 N s/m, 4 ms (docs/plant.md); 5 % is the target.
  EXPECT_NEAR(g["identified"]["harness_stiffness_npm"].get<double>(), 8000.0, 400.0);
  EXPECT_NEAR(g["identified"]["harness_damping_nspm"].get<double>(), 400.0, 20.0);
  EXPECT_NEAR(g["identified"]["delay_s"].get<double>(), 0.004, 0.0002);
  EXPECT_DOUBLE_EQ(g["controller"]["harness_stiffness_npm"].get<double>(),
                   g["identified"]["harness_stiffness_npm"].get<double>());
  EXPECT_DOUBLE_EQ(g["controller"]["prediction_feedforward"].get<double>(), 1.0);
  r = run("simulate --lift constant --duration 6 --gains " + gains + " --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.err;
  // The classic constant BWS (no prediction feed-forward), chosen in the file
  // and recorded in the manifest.
  nlohmann::json classic = g;
  classic["controller"]["prediction_feedforward"] = 0.0;
  const std::string classic_file = (out / "classic.json").string();
  std::ofstream(classic_file) << classic.dump();
  r = run("simulate --lift constant --duration 6 --gains " + classic_file + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json m = nlohmann::json::parse(slurp(fs::path(last_line(r.out)) / "manifest.json"));
  EXPECT_DOUBLE_EQ(m["lift"]["prediction_feedforward"].get<double>(), 0.0);
}

TEST(LiftCli, BadInputGetsOneLineThatNamesIt) {
  const fs::path out = fresh_dir("lift_cli_bad");
  CliResult r = run("simulate --lift sideways --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws simulate: --lift: unknown BWS strategy 'sideways' (expected constant, vcha or blend)\n");
  r = run("simulate --lift constant --fault gremlins@3 --out " + out.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("unknown fault 'gremlins'"), std::string::npos) << r.err;
  r = run("simulate --lift constant --fault load_cell_stuck --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("must read NAME@SECONDS"), std::string::npos) << r.err;
  r = run("simulate --fault load_cell_stuck@3 --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws simulate: --fault needs --lift\n");
  const std::string bad_gains = (out / "bad.json").string();
  std::ofstream(bad_gains) << R"({"format": "bws-gains-1", "controller": {"harness_stiffness_npm": -3}})";
  r = run("simulate --lift constant --gains " + bad_gains + " --out " + out.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bws simulate: " + bad_gains +
                       ": controller.harness_stiffness_npm must be a positive number, got -3\n");
  std::ofstream(bad_gains) << R"({"format": "bws-gains-1", "controller": {"harness_stiffness_npm": 8000,
      "admittance_mass_kg": 2.6, "admittance_damping_nspm": 232, "force_filter_hz": 25, "prediction_feedforward": 1.5}})";
  r = run("simulate --lift constant --gains " + bad_gains + " --out " + out.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bws simulate: " + bad_gains + ": controller.prediction_feedforward must be a number in [0, 1], got 1.5\n");
  const std::string bad_device = (out / "device.json").string();
  std::ofstream(bad_device) << R"({"name": "x"})";
  r = run("simulate --lift constant --device " + bad_device + " --out " + out.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(bad_device), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("missing key"), std::string::npos) << r.err;
  r = run("identify --sim --record x.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws identify: give either --record FILE[,FILE] or --sim\n");
  const std::string record = (out / "record.csv").string();
  std::ofstream(record) << "t_s,commanded_position_m\n0,1\n";
  r = run("identify --record " + record);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bws identify: " + record + ":1: missing column 'commanded_velocity_mps' (header: t_s,commanded_position_m)\n");
}
