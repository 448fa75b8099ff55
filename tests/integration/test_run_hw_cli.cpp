// `bws run --hw` against `bws sim-rig` in a child process: the live path of a
// clinic session (docs/hardware.md) with the real programs on the real UDP
// bridge on loopback. The lift, treadmill and load cell are driven through
// their CANopen drivers, the five IMU streams come off the bus through the
// receiver, the session runs on the wall clock. Two real-time processes:
// this binary runs alone (SERIAL).
#include "cli_runner.hpp"
#include "hardware/simcan/udp_ports.hpp"
#include "support/bws_child.hpp"
#include "support/child_process.hpp"

#include <gmock/gmock.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <thread>

using namespace bws_cli;
using ::testing::HasSubstr;

namespace {

fs::path source_dir() { return fs::path(std::getenv("BWS_SOURCE_DIR")); }
std::string subject() { return (source_dir() / "protocols/subjects/sim-hemi-01.json").string(); }
std::string device() { return (source_dir() / "hardware/devices/reference_lift.json").string(); }

// About 25 s: constant BWS, then VCHA, at 0.8 m/s.
const char* kProtocol =
    "local study = require 'study'\n"
    "study.phase('walk', function()\n"
    "  study.lift { mode = 'constant', ratio = 0.3 }\n"
    "  study.speed(0.8, 0.2)\n"
    "  study.wait_until { cycles = 3 }\n"
    "  study.capture('constant-0.8', 4)\n"
    "  study.lift { mode = 'vcha' }\n"
    "  study.wait_until { cycles = 4 }\n"
    "end)\n";

CliResult run_hw(const fs::path& protocol, const std::string& bus, const fs::path& dir, const std::string& extra = "") {
  return run("run " + protocol.string() + " --hw " + device() + " --bus " + bus + " --subject " + subject() +
             " --out " + dir.string() + extra);
}

// Every BWS_SAFETY transition away from normal, for failure messages: which
// watchdog fired, and when.
// The first dozen (a hold repeats its state every 100 ms).
std::string departures(const fs::path& session) {
  std::string out;
  int n = 0;
  for (const auto& row : rows(session / "csv/BWS_SAFETY.csv"))
    if (row[1] != "0" && ++n <= 12) out += "\n  " + row[0] + " us: " + row[4];
  if (n > 12) out += "\n  ... and " + std::to_string(n - 12) + " more";
  return out.empty() ? " none" : out;
}

// The longer of sim-rig's longest step and latest start [ms], from the
// summary it prints when it ends (-1 if there is none).
double rig_stall_ms(const std::string& log) {
  double longest = -1, latest = -1;
  const auto at = log.find("steps: longest ");
  if (at == std::string::npos ||
      std::sscanf(log.c_str() + at, "steps: longest %lf ms, latest start %lf ms", &longest, &latest) != 2)
    return -1;
  return std::max(longest, latest);
}

// `bws sim-rig` on udp:BASE for `duration` seconds, its output in dir/sim-rig.log.
bws_test::BwsChild start_rig(const fs::path& dir, const std::string& base, const std::string& duration) {
  return bws_test::BwsChild({"sim-rig", "--bus", "udp:" + base, "--subject", subject(), "--duration", duration},
                            (dir / "sim-rig.log").string());
}

// The session starts once the rig says it is on the bus, as an operator
// starts it: the engine's first SDO is resent for a second (a rig booting),
// and a sanitized rig on a loaded machine can take longer than that to start.
bool rig_listening(bws_test::BwsChild& rig) {
  return rig.started() && rig.printed_within("sim-rig on ", std::chrono::seconds(30));
}

}  // namespace

TEST(RunHw, AProtocolRunsOnTheRigOverTheBusWithItsImuStreams) {
  const auto dir = fresh_dir("run_hw");
  const std::string base = std::to_string(bws::testing::udp_test_port(0));
  const fs::path protocol = write(dir / "walk.lua", kProtocol);
  // One session against a fresh sim-rig; the rig is stopped after it and
  // prints its own step timing.
  struct Attempt {
    CliResult r;
    fs::path session;
    nlohmann::json manifest;
    std::string rig_log;
    double rig_stall_ms = 0;
    bool rig_ran_through = false;
  };
  auto attempt = [&](int k) {
    Attempt a;
    const fs::path d = dir / ("attempt-" + std::to_string(k));
    fs::create_directories(d);
    bws_test::BwsChild rig = start_rig(d, base, "120");
    if (!rig_listening(rig)) {
      a.rig_log = slurp(d / "sim-rig.log");
      return a;
    }
    // --max-duration: a session that never finishes its protocol fails here, not at the ctest timeout.
    a.r = run_hw(protocol, "udp:" + base, d, " --max-duration 90");
    a.rig_ran_through = !rig.exited_within(std::chrono::milliseconds(0));
    rig.stop();
    a.rig_log = slurp(d / "sim-rig.log");
    a.rig_stall_ms = rig_stall_ms(a.rig_log);
    if (a.r.code == 0) {
      a.session = last_line(a.r.out);
      a.manifest = nlohmann::json::parse(slurp(a.session / "manifest.json"));
    }
    return a;
  };
  Attempt a = attempt(0);
  // The fixture's own failure is not the engine's: when the simulated rig
  // itself stalled past the load cell's 20 ms (its step timing says so; seen
  // once under ASan, a 26.9 ms step), the session holding on the silent rig
  // is right, and the run is repeated once. A stall of the engine is no
  // excuse (watched time), and neither is a departure with a punctual rig.
  if (a.r.code == 0 && a.manifest["lift"]["final_safety_state"] != "normal" && a.rig_stall_ms > 15.0) {
    std::printf("sim-rig stalled for %.1f ms by its own timing; the session held on the silent rig:%s\n"
                "running again once\n",
                a.rig_stall_ms, departures(a.session).c_str());
    a = attempt(1);
  }
  ASSERT_EQ(a.r.code, 0) << a.r.err << "\nsim-rig: " << a.rig_log;
  EXPECT_TRUE(a.rig_ran_through) << "sim-rig ended early";
  const fs::path& session = a.session;
  const nlohmann::json& manifest = a.manifest;
  EXPECT_EQ(manifest["outcome"], "completed");
  EXPECT_EQ(manifest["hardware"]["bus"], "udp:" + base + ":0:4");
  EXPECT_EQ(manifest["parameters"]["sample_source"], "imu_bus");
  EXPECT_EQ(manifest["parameters"]["realtime"], true);
  // It made itself real time (this test runs as started: SCHED_OTHER), and
  // where the machine refuses, says what it ran as instead.
  if (bws::test::sched_fifo_permitted())
    EXPECT_EQ(manifest["scheduling"], "SCHED_FIFO 80");
  else
    EXPECT_THAT(manifest["scheduling"].get<std::string>(), ::testing::StartsWith("SCHED_OTHER"));
  // The walker's IMU error model and variability made none of these samples.
  EXPECT_FALSE(manifest["parameters"].contains("imu_errors"));
  EXPECT_FALSE(manifest["parameters"].contains("variability"));
  EXPECT_EQ(manifest["lift"]["final_safety_state"], "normal")
      << "departures:" << departures(session) << "\nloop stalls " << manifest["lift"]["loop_stalls"]
      << ", longest tick gap " << manifest["lift"]["longest_tick_gap_ms"] << " ms\nsim-rig: " << a.rig_log;
  // The real rig has no truth and no insoles.
  EXPECT_FALSE(fs::exists(session / "csv/BWS_TRUTH.csv"));
  EXPECT_FALSE(fs::exists(session / "csv/BWS_FOOT.csv"));
  // The IMU streams: after the receiver's first output delay, every sensor
  // sample is there (a stale one is status != 0).
  const auto imu = rows(session / "csv/BWS_IMU.csv");
  ASSERT_GT(imu.size(), 5u * 100 * 20);
  size_t after_start = 0, stale = 0;
  for (size_t i = 1; i < imu.size(); ++i) {
    if (std::stoll(imu[i][0]) < 100'000) continue;
    ++after_start;
    stale += imu[i].back() != "0";
  }
  EXPECT_LT(stale, after_start / 200) << stale << " of " << after_start << " sensor samples stale";
  // Kinematics and cycles from them match the same protocol run on the same
  // (seeded) walker and plant in simulation, where nothing crosses a bus:
  // per leg the mean hip and knee ranges of motion within 3 degrees (1.6 seen:
  // the live walker steps off when the belt moves, so its strides differ).
  const auto sim = run("run " + protocol.string() + " --sim --subject " + subject() + " --out " +
                       (dir / "sim").string());
  ASSERT_EQ(sim.code, 0) << sim.err;
  auto per_leg = [](const fs::path& csv) {
    struct Leg { int n = 0; double hip = 0, knee = 0, speed = 0; };
    std::array<Leg, 2> legs{};
    const auto cycles = rows(csv);
    for (size_t i = 1; i < cycles.size(); ++i) {
      Leg& l = legs[static_cast<size_t>(std::stoi(cycles[i][1]))];
      ++l.n;
      l.hip += std::stod(cycles[i][7]);   // hip_rom_deg
      l.knee += std::stod(cycles[i][8]);  // knee_rom_deg
      l.speed += std::stod(cycles[i][9]);
    }
    for (Leg& l : legs) l.hip /= l.n, l.knee /= l.n, l.speed /= l.n;
    return legs;
  };
  const auto live = per_leg(session / "csv/BWS_GAIT_CYCLE.csv");
  const auto simulated = per_leg(fs::path(last_line(sim.out)) / "csv/BWS_GAIT_CYCLE.csv");
  for (int side = 0; side < 2; ++side) {
    EXPECT_GE(live[side].n, 8) << "side " << side;
    EXPECT_NEAR(live[side].n, simulated[side].n, 4) << "side " << side;
    EXPECT_NEAR(live[side].hip, simulated[side].hip, 3.0) << "hip ROM, side " << side;
    EXPECT_NEAR(live[side].knee, simulated[side].knee, 3.0) << "knee ROM, side " << side;
    EXPECT_NEAR(live[side].speed, 0.8, 0.1) << "side " << side;
  }
  // Regression replays work on live sessions too: the recorded IMU stream
  // replayed gives the same cycles, at the live cycles' times within 20 ms
  // (two samples): equal in most runs, but a sample the live session took a
  // tick late, or never (a schedule skip), moves a hip peak by about 1 ms.
  const auto replayed = run("replay " + session.string() + " --out " + (dir / "replay").string());
  ASSERT_EQ(replayed.code, 0) << replayed.err;
  const auto live_cycles = rows(session / "csv/BWS_GAIT_CYCLE.csv");
  const auto replay_cycles = rows(fs::path(last_line(replayed.out)) / "csv/BWS_GAIT_CYCLE.csv");
  ASSERT_EQ(replay_cycles.size(), live_cycles.size());
  for (size_t i = 1; i < live_cycles.size(); ++i) {
    EXPECT_EQ(replay_cycles[i][1], live_cycles[i][1]) << "side of cycle row " << i;
    EXPECT_NEAR(std::stod(replay_cycles[i][3]), std::stod(live_cycles[i][3]), 0.02) << "start_s of cycle row " << i;
  }
  // The lift moved under the session's control: constant BWS, then VCHA tracking.
  EXPECT_TRUE(fs::exists(session / "csv/BWS_LIFT_STATE.csv"));
  EXPECT_THAT(slurp(session / "csv/BWS_PROTOCOL.csv"), HasSubstr("constant-0.8"));
}

// The engine descheduled mid-session, as a loaded machine or a VM's host
// does: the whole `bws run` process stopped for 40 ms, six times, while the
// rig ran on. Frames waited in the socket with their arrival stamps, the load
// cell had no SYNC to answer: no sensor was silent, and the session stays
// normal (docs/safety.md, watched time). Before, one such stall took the
// load cell for stale (hold) or the buffered IMU frames for a clock jump.
TEST(RunHw, TheEngineDescheduledMidSessionIsNotASensorFault) {
  const auto dir = fresh_dir("run_hw_stalled");
  const std::string base = std::to_string(bws::testing::udp_test_port(3));
  bws_test::BwsChild rig = start_rig(dir, base, "120");
  ASSERT_TRUE(rig_listening(rig)) << slurp(dir / "sim-rig.log");
  const fs::path protocol = write(dir / "walk.lua", kProtocol);
  bws_test::BwsChild session_run({"run", protocol.string(), "--hw", device(), "--bus", "udp:" + base, "--subject",
                                  subject(), "--out", dir.string(), "--max-duration", "90"},
                                 (dir / "run.log").string());
  ASSERT_TRUE(session_run.started());
  std::this_thread::sleep_for(std::chrono::seconds(9));  // bring-up, calibration, walking under constant BWS
  for (int k = 0; k < 6; ++k) {
    ASSERT_EQ(::kill(session_run.pid(), SIGSTOP), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
    ASSERT_EQ(::kill(session_run.pid(), SIGCONT), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  }
  ASSERT_TRUE(session_run.exited_within(std::chrono::seconds(90))) << slurp(dir / "run.log");
  ASSERT_TRUE(WIFEXITED(session_run.status()) && WEXITSTATUS(session_run.status()) == 0) << slurp(dir / "run.log");
  const fs::path session = last_line(slurp(dir / "run.log"));
  const auto manifest = nlohmann::json::parse(slurp(session / "manifest.json"));
  EXPECT_EQ(manifest["outcome"], "completed");
  EXPECT_EQ(manifest["lift"]["final_safety_state"], "normal") << "departures:" << departures(session);
  // Each stop was seen as a stall of the loop (a gap of nearly the 40 ms: a
  // stop that lands mid-period loses up to a period of it; 38 ms seen).
  EXPECT_GE(manifest["lift"]["loop_stalls"].get<int>(), 6);
  EXPECT_GE(manifest["lift"]["longest_tick_gap_ms"].get<double>(), 30.0);
  // And the IMU streams came through nearly whole: fewer than 1 sensor sample
  // in 500 stale after the start (0 to 10 of 13 500 seen, around the stops).
  size_t after_start = 0, stale = 0;
  for (const auto& row : rows(session / "csv/BWS_IMU.csv")) {
    if (std::stoll(row[0]) < 100'000) continue;
    ++after_start;
    stale += row.back() != "0";
  }
  EXPECT_LT(stale, after_start / 500) << stale << " of " << after_start << " sensor samples stale";
}

TEST(RunHw, WhenTheRigFallsSilentMidSessionTheLiftHoldsAtOnceAndStaysHeld) {
  const auto dir = fresh_dir("run_hw_silent");
  const std::string base = std::to_string(bws::testing::udp_test_port(2));
  // The rig (all its nodes at once) goes silent after 8 s of its own time;
  // the protocol would walk for 200 cycles; the session ends at 14 s.
  bws_test::BwsChild rig = start_rig(dir, base, "8");
  ASSERT_TRUE(rig_listening(rig)) << slurp(dir / "sim-rig.log");
  const fs::path protocol = write(dir / "long.lua",
                                  "local study = require 'study'\n"
                                  "study.phase('walk', function()\n"
                                  "  study.lift { mode = 'constant', ratio = 0.3 }\n"
                                  "  study.speed(0.8, 0.2)\n"
                                  "  study.wait_until { cycles = 200 }\n"
                                  "end)\n");
  const auto r = run_hw(protocol, "udp:" + base, dir, " --max-duration 14");
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path session = last_line(r.out);
  const auto manifest = nlohmann::json::parse(slurp(session / "manifest.json"));
  EXPECT_EQ(manifest["outcome"], "max_duration") << r.err;
  EXPECT_EQ(manifest["lift"]["final_safety_state"], "hold") << "departures:" << departures(session);
  // The last fresh load-cell reading (status 0) marks the rig's end.
  int64_t last_fresh_us = -1;
  for (const auto& row : rows(session / "csv/BWS_FORCE.csv"))
    if (row.back() == "0") last_fresh_us = std::stoll(row[0]);
  ASSERT_GT(last_fresh_us, 3'000'000);
  // The first departure from normal is a hold on the load cell, the fastest
  // watchdog (20 ms; 10 ms after the last fresh reading seen here, a loaded
  // machine can land it a few skipped ticks later: 60 ms allowed, still
  // before the 50 ms IMU watchdog could have fired on the 30 ms-late IMU
  // stream); it never goes back to normal; both drives' heartbeats are lost.
  int64_t first_hold_us = -1;
  bool normal_after = false, lift_hb = false, belt_hb = false;
  for (const auto& row : rows(session / "csv/BWS_SAFETY.csv")) {
    const int state = std::stoi(row[1]);
    if (first_hold_us < 0 && state != 0 && row[4].find("envelope") == std::string::npos) {
      EXPECT_EQ(state, 2) << row[4];
      EXPECT_EQ(row[3], "4") << "cause of the first hold: " << row[4];  // CAUSE_LOADCELL_RANGE
      first_hold_us = std::stoll(row[0]);
    }
    if (first_hold_us >= 0 && state == 0) normal_after = true;
    lift_hb = lift_hb || row[4] == "lift heartbeat lost (heartbeat consumer timeout)";
    belt_hb = belt_hb || row[4] == "treadmill heartbeat lost (heartbeat consumer timeout)";
  }
  ASSERT_GT(first_hold_us, 0) << "departures:" << departures(session);
  // Ages count in watched time (docs/safety.md): a loop stall on a loaded VM
  // between the rig's end and the hold delays the hold by the stall, as it
  // should. The longest wake-up lateness or tick of the loop-stats windows
  // that cover the span is allowed on top of the 60 ms.
  double stall_us = 0;
  const fs::path loop_csv = session / "csv/BWS_LOOP.csv";
  std::vector<std::string> header;
  {
    const std::string text = slurp(loop_csv);
    std::istringstream line(text.substr(0, text.find('\n')));
    for (std::string cell; std::getline(line, cell, ',');) header.push_back(cell);
  }
  const auto loop = rows(loop_csv);  // without its header
  for (const char* column : {"lateness_max_us", "tick_max_us"}) {
    const size_t c = static_cast<size_t>(std::find(header.begin(), header.end(), column) - header.begin());
    ASSERT_LT(c, header.size()) << loop_csv << " has no column " << column;
    for (const auto& row : loop) {
      const int64_t t = std::stoll(row[0]);  // the end of a one-second window
      if (t >= last_fresh_us && t - 1'000'000 <= first_hold_us) stall_us = std::max(stall_us, std::stod(row[c]));
    }
  }
  EXPECT_LE(first_hold_us - last_fresh_us, 60'000 + stall_us)
      << "last fresh load cell at " << last_fresh_us << " us; loop's longest stall " << stall_us
      << " us; rig's longest stall " << rig_stall_ms(slurp(dir / "sim-rig.log")) << " ms; departures:"
      << departures(session);
  EXPECT_FALSE(normal_after) << "departures:" << departures(session);
  EXPECT_TRUE(lift_hb) << "departures:" << departures(session);
  EXPECT_TRUE(belt_hb) << "departures:" << departures(session);
}

TEST(RunHw, WithNoRigOnTheBusNothingMovesAndTheErrorNamesTheDrive) {
  const auto dir = fresh_dir("run_hw_absent");
  const std::string base = std::to_string(bws::testing::udp_test_port(1));
  const auto r = run_hw(write(dir / "walk.lua", kProtocol), "udp:" + base, dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("lift (node 1): configure: SDO"));
  EXPECT_THAT(r.err, HasSubstr("timed out"));
  // A subject the virtual walker could not stand in for (leg length / height
  // 0.41, Lovett II) gets as far on a live rig: to the drives.
  const fs::path real_body = write(dir / "s-09.json",
                                   "{\"format\": \"bws-subject-1\", \"pseudonym\": \"S-09\", \"height_m\": 1.7, "
                                   "\"leg_length_m\": 0.7, \"mass_kg\": 70, \"paretic_side\": \"left\", \"lovett\": \"II\"}");
  const auto other = run("run " + (dir / "walk.lua").string() + " --hw " + device() + " --bus udp:" + base +
                         " --subject " + real_body.string() + " --out " + dir.string());
  EXPECT_EQ(other.code, 1);
  EXPECT_THAT(other.err, HasSubstr("lift (node 1): configure: SDO")) << other.err;
}

TEST(RunHw, BusOptionsAreCheckedBeforeAnySession) {
  const auto dir = fresh_dir("run_hw_usage");
  const fs::path proto = write(dir / "walk.lua", kProtocol);
  auto r = run("run " + proto.string() + " --sim --bus udp:47000 --subject " + subject());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--bus goes with --hw"));
  r = run_hw(proto, "udp:nope", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("udp:nope"));
  r = run("run " + proto.string() + " --hw " + device() + " --device other.json --subject " + subject());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("would be a second one"));
  EXPECT_TRUE(fs::is_empty(dir / "walk.lua") == false);
  EXPECT_FALSE(fs::exists(dir / "sessions"));
}
