// `bws simulate --drive udp:PORT` against `bws sim-drive` in a child process:
// the real programs, the real UDP bridge on loopback. (A drive process that
// sends garbage cannot crash the engine: UdpBus drops and counts malformed
// datagrams, tests/hardware/can/test_udp_bus.cpp; DriveHost refuses bad
// simulation frames, test_drive_host.cpp.)
#include "integration/cli_runner.hpp"
#include "udp_ports.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <spawn.h>
#include <thread>

extern char** environ;

namespace {

using ::testing::HasSubstr;

// `bws sim-drive` as a child process; killed (SIGTERM, then SIGKILL) at the end.
class SimDriveChild {
 public:
  SimDriveChild(const std::string& bus, const std::string& log) {
    std::vector<std::string> args = {BWS_BINARY, "sim-drive", "--bus", bus, "--sessions", "1"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    if (posix_spawn(&pid_, BWS_BINARY, &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~SimDriveChild() {
    if (pid_ <= 0) return;
    if (!exited_within(std::chrono::milliseconds(0))) {
      ::kill(pid_, SIGTERM);
      if (!exited_within(std::chrono::seconds(2))) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
      }
    }
  }
  bool started() const { return pid_ > 0; }
  // Waits (bounded) for the child to exit; true with its exit status in status().
  bool exited_within(std::chrono::milliseconds limit) {
    if (reaped_) return true;
    const auto deadline = std::chrono::steady_clock::now() + limit;
    do {
      if (::waitpid(pid_, &status_, WNOHANG) == pid_) return reaped_ = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    } while (std::chrono::steady_clock::now() < deadline);
    return false;
  }
  int status() const { return status_; }

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  bool reaped_ = false;
};

TEST(SimDriveCli, EngineRunsAConstantBwsSessionAgainstTheDriveProcess) {
  const auto dir = bws_cli::fresh_dir("simcan_udp");
  const std::string base = std::to_string(bws::testing::udp_test_port(5));
  SimDriveChild drive("udp:" + base, (dir / "sim-drive.log").string());
  ASSERT_TRUE(drive.started());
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
