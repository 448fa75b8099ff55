// `bws simulate --drive udp:PORT` against `bws sim-drive` in a child process:
// the real programs, the real UDP bridge on loopback. (A drive process that
// sends garbage cannot crash the engine: UdpBus drops and counts malformed
// datagrams, tests/hardware/can/test_udp_bus.cpp; DriveHost refuses bad
// simulation frames, test_drive_host.cpp.)
#include "integration/cli_runner.hpp"
#include "support/bws_child.hpp"
#include "udp_ports.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

using ::testing::HasSubstr;

TEST(SimDriveCli, EngineRunsAConstantBwsSessionAgainstTheDriveProcess) {
  const auto dir = bws_cli::fresh_dir("simcan_udp");
  const std::string base = std::to_string(bws::testing::udp_test_port(5));
  bws_test::BwsChild drive({"sim-drive", "--bus", "udp:" + base, "--sessions", "1"}, (dir / "sim-drive.log").string());
  ASSERT_TRUE(drive.started());
  // The engine resends BODY, SEED and START until READY; a BODY sent before
  // the drive process bound its port is lost while the START after it is not
  // (one refused frame, then the resend works). Start as an operator does:
  // once the drive process says it is listening.
  ASSERT_TRUE(drive.printed_within("waiting for an engine", std::chrono::seconds(20)))
      << bws_cli::slurp(dir / "sim-drive.log");
  const auto r = bws_cli::run("simulate --lift constant --drive udp:" + base +
                              " --duration 6 --no-estimation --seed 2 --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string session = bws_cli::last_line(r.out);
  const auto manifest = nlohmann::json::parse(bws_cli::slurp(std::filesystem::path(session) / "manifest.json"));
  const auto& lift = manifest["lift"];
  EXPECT_EQ(lift["strategy"], "constant");
  EXPECT_EQ(lift["final_safety_state"], "normal");
  ASSERT_TRUE(lift["true_force_error_rms_pct_bw"].is_number());
  EXPECT_LT(lift["true_force_error_rms_pct_bw"].get<double>(), 6.0);
  // --sessions 1: the drive process leaves by itself once the engine said END.
  ASSERT_TRUE(drive.exited_within(std::chrono::seconds(5)));
  EXPECT_TRUE(WIFEXITED(drive.status()) && WEXITSTATUS(drive.status()) == 0);
  const std::string log = bws_cli::slurp(dir / "sim-drive.log");
  EXPECT_THAT(log, HasSubstr("sim-drive on udp:" + base + ":1/4"));
  EXPECT_THAT(log, HasSubstr("1 sessions, 6000 plant steps, 0 refused frames"));
  std::filesystem::remove_all(dir);
}

TEST(SimDriveCli, BadDriveAndBusSpecsAreUsageErrorsNamingTheValue) {
  auto r = bws_cli::run("simulate --lift constant --no-estimation --drive canbus --duration 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--drive must be sim, virtual or udp:BASE[:SLOT], got 'canbus'"));
  r = bws_cli::run("simulate --lift constant --no-estimation --drive udp:notaport --duration 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("udp:notaport"));
  r = bws_cli::run("simulate --drive virtual --duration 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--drive needs --lift"));
  r = bws_cli::run("sim-drive --bus socketcan:can0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--bus must be udp:BASE[:SLOT[:SLOTS]], got 'socketcan:can0'"));
  r = bws_cli::run("sim-drive");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--bus udp:BASE[:SLOT] is required"));
}

TEST(SimDriveCli, FaultListNamesBusOffForTheCanDrives) {
  const auto r = bws_cli::run("simulate --lift constant --no-estimation --drive virtual --fault list");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("treadmill_heartbeat_lost bus_off"));
}

}  // namespace
