// `bws check` and `bws run --sim`, driven as a protocol author and the clinic
// drive them: the paper's protocol end to end, exit codes, clipped requests,
// protocols that never end, script errors (the lift holds, the message names
// file and line), runaway scripts, hostile scripts, clinic approval and bad
// subject files.
#include "cli_runner.hpp"

#include <gmock/gmock.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <sstream>
#include <vector>

using namespace bws_cli;
using ::testing::HasSubstr;

namespace {

fs::path source_dir() { return fs::path(std::getenv("BWS_SOURCE_DIR")); }

// Walks two seconds after the standing calibration, then does `body`.
std::string protocol_after_walking(const std::string& body) {
  return "bws.protocol.phase(\"walk\")\nbws.treadmill.set_speed(0.8, 0.2)\nbws.wait.seconds(2)\n" + body;
}

// A library call that runs long: a string pattern that backtracks, O(n^4):
// about 0.7 s for n = 100 here. Pattern steps count toward the instruction
// budget, so the run raises it out of the way (--script-budget 1e15).
std::string slow_library_call(int n) {
  return "string.find(string.rep('a', " + std::to_string(n) + "), string.rep('a-', 4) .. 'b')\n";
}

}  // namespace

TEST(RunCli, ThePapersProtocolChecksCleanWithEveryCondition) {
  const CliResult r = run("check " + (source_dir() / "protocols/vcha_study.lua").string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["clipped"].empty()) << j["clipped"].dump();
  EXPECT_EQ(j["outcome"], "completed");
  std::vector<std::string> names;
  for (const auto& p : j["phases"]) {
    names.push_back(p["name"]);
    ASSERT_TRUE(p.contains("start_s") && p.contains("duration_s") && p.contains("cycles")) << p.dump();
  }
  for (const char* c : {"warm-up", "constant-0.8", "vcha-0.8", "constant-1.0", "vcha-1.0", "constant-1.2", "vcha-1.2"})
    EXPECT_NE(std::find(names.begin(), names.end(), c), names.end()) << c;
  for (const auto& p : j["phases"]) {
    const std::string n = p["name"];
    if (n.rfind("constant-", 0) == 0 || n.rfind("vcha-", 0) == 0) {
      // 5 settling + 20 captured cycles of the paretic leg; both legs count here.
      EXPECT_GE(p["cycles"].get<int>(), 2 * 25 - 2) << n;
    }
  }
}

TEST(RunCli, ARequestOutsideTheEnvelopeIsClippedReportedAndFailsTheCheck) {
  const fs::path dir = fresh_dir("run_clip");
  const fs::path p = write(dir / "clip.lua", protocol_after_walking("bws.lift.set_support_ratio(0.95)\nbws.wait.seconds(1)\n"));
  const CliResult r = run("check " + p.string() + " --json");
  EXPECT_EQ(r.code, 2) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["clipped"].size(), 1u) << r.out;
  const auto& c = j["clipped"][0];
  EXPECT_EQ(c["command"], "bws.lift.set_support_ratio");
  EXPECT_DOUBLE_EQ(c["requested"].get<double>(), 0.95);
  // 600 N harness maximum over 70 kg x 9.81.
  EXPECT_NEAR(c["granted"].get<double>(), 600.0 / (70 * 9.81), 1e-9);
  EXPECT_THAT(c["limit"].get<std::string>(), HasSubstr("force_max_n 600 N"));
  EXPECT_THAT(r.err, HasSubstr("1 request(s) outside the envelope were clipped"));
}

TEST(RunCli, AClippedRequestInASessionIsOnBwsSafety) {
  const fs::path dir = fresh_dir("run_clip_session");
  const fs::path p = write(dir / "clip.lua", protocol_after_walking("bws.treadmill.set_speed(5.0)\nbws.wait.seconds(1)\n"));
  const CliResult r = run("run " + p.string() + " --sim --subject " +
                          (source_dir() / "protocols/subjects/sim-hemi-01.json").string() + " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string safety = slurp(fs::path(last_line(r.out)) / "csv/BWS_SAFETY.csv");
  EXPECT_THAT(safety, HasSubstr("protocol request clipped: bws.treadmill.set_speed 5 -> 2 (treadmill speed_max_mps 2 m/s)"));
}

TEST(RunCli, TheBeltStartsFromRestOnTheProtocolsRamp) {
  // The protocol ramps to 0.8 m/s at 0.2 m/s^2 once walking starts (3 s). The
  // belt's demand follows that ramp from zero: before, the session asked for
  // the walker's own first speed for one sample at gait onset, and the belt
  // started towards it before the ramp took over.
  const fs::path dir = fresh_dir("run_belt_start");
  const fs::path p = write(dir / "walk.lua", "bws.treadmill.set_speed(0.8, 0.2)\nbws.wait.seconds(5)\n");
  const CliResult r = run("run " + p.string() + " --sim --subject " +
                          (source_dir() / "protocols/subjects/sim-hemi-01.json").string() + " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  double start_s = -1, last = 0;
  int ramp_rows = 0;
  for (const auto& row : rows(fs::path(last_line(r.out)) / "csv/BWS_TREADMILL.csv")) {
    const double t = std::stod(row[0]) * 1e-6, commanded = std::stod(row[1]);
    if (start_s < 0 && commanded > 0) start_s = t;
    if (start_s < 0 || t > start_s + 4.0) continue;
    // On the ramp (10 ms rows): never above 0.2 m/s^2 from where it started, never falling.
    EXPECT_LE(commanded, 0.2 * (t - start_s) + 0.002 + 1e-9) << "at " << t << " s";
    EXPECT_GE(commanded, last - 1e-12) << "at " << t << " s";
    last = commanded;
    ++ramp_rows;
  }
  EXPECT_NEAR(start_s, 3.0, 0.05);
  EXPECT_GT(ramp_rows, 300);
  EXPECT_NEAR(last, 0.8, 1e-9);
}

TEST(RunCli, ARecalibrationIsPromptedOnSchedule) {
  const fs::path dir = fresh_dir("run_recalibration");
  // 0.05 min = 3 s: prompts at 3 s and 6 s of walking; the protocol (5 s) and
  // the rest after it (3 s) end before the third.
  const fs::path p = write(dir / "walk.lua", "bws.treadmill.set_speed(0.8, 0.2)\nbws.wait.seconds(5)\n");
  const CliResult r = run("run " + p.string() + " --sim --recalibrate-every 0.05 --subject " +
                          (source_dir() / "protocols/subjects/sim-hemi-01.json").string() + " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string log = slurp(fs::path(last_line(r.out)) / "csv/BWS_PROTOCOL.csv");
  EXPECT_THAT(log, HasSubstr("recalibration due: the IMU calibration is 0.05 min old"));
  EXPECT_THAT(log, HasSubstr("recalibration due: the IMU calibration is 0.1 min old"));
  EXPECT_EQ(log.find("is 0.15 min old"), std::string::npos);
}

TEST(RunCli, AProtocolThatNeverEndsFailsTheCheckAtItsMaximumDuration) {
  const fs::path dir = fresh_dir("run_forever");
  const fs::path p = write(dir / "forever.lua", "while true do bws.wait.seconds(1) end\n");
  const CliResult r = run("check " + p.string() + " --max-duration 20");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("was still running after 20 s of simulated time"));
}

// A wait that ends past the maximum duration has its verdict at once: a
// 4-hour maximum took minutes to simulate for a foregone answer. The site is
// the protocol's own line, also when a module (study.rest) does the waiting.
TEST(RunCli, AWaitPastTheMaximumDurationFailsTheCheckAtOnce) {
  const fs::path dir = fresh_dir("run_wait_past_end");
  // The wait is study.rest's (a module) inside a local helper: the site is
  // the protocol file's own innermost line, the helper's.
  const fs::path p = write(dir / "long.lua",
                           "local study = require 'study'\n"
                           "bws.treadmill.set_speed(0.8, 0.2)\n"
                           "bws.wait.seconds(2)\n"
                           "local function sit_out() study.rest(1e300) end\n"
                           "sit_out()\n");
  const fs::path kept = dir / "kept";
  CliResult r = run("check " + p.string() + " --json --keep " + kept.string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(p.string() + ":4: bws.wait.seconds at "));
  EXPECT_THAT(r.err, HasSubstr(" waits until 1e+300 s, past --max-duration 14400 s: the protocol would still be "
                               "running at the end (simulated to "));
  EXPECT_THAT(r.err, HasSubstr("so that its callbacks ran on 60 s of the wait, and no further)"));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["outcome"], "max_duration");
  EXPECT_LT(j["duration_s"].get<double>(), 90.0);
  EXPECT_EQ(j["idle_cut"]["site"], p.string() + ":4");
  EXPECT_EQ(j["idle_cut"]["wait_ends_s"].get<double>(), 1e300);
  EXPECT_EQ(j["idle_cut"]["cycles"].get<double>(), 0.0);
  EXPECT_NEAR(j["idle_cut"]["at_s"].get<double>() - j["idle_cut"]["wait_seen_s"].get<double>(), 60.0, 0.01);
  // The kept session says why it is short.
  fs::path session;
  for (const auto& e : fs::directory_iterator(kept)) session = e.path();
  const nlohmann::json m = nlohmann::json::parse(slurp(session / "manifest.json"));
  EXPECT_EQ(m["outcome"], "max_duration");
  EXPECT_EQ(m["idle_cut"]["site"], p.string() + ":4");
  EXPECT_EQ(m["idle_cut"]["max_duration_s"].get<double>(), 14400.0);
  EXPECT_TRUE(fs::exists(session / "csv/BWS_PROTOCOL.csv"));  // kept: a whole session folder

  // The grace is for the callbacks: one that fails on every cycle still
  // fails the check as a script error, naming its line.
  const fs::path failing = write(dir / "failing.lua",
                                 "bws.on_cycle(function(ev) error('no cycle expected') end)\n"
                                 "bws.treadmill.set_speed(0.8, 0.2)\n"
                                 "bws.wait.seconds(1e9)\n");
  r = run("check " + failing.string());
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr(failing.string() + ":1: no cycle expected"));

  // A cycle wait for more cycles than the time left can hold: a leg's hip
  // peaks are at least 0.4 s apart, so 40 000 cycles of either leg (20 000
  // each) need at least 7999.6 s: past a 3600 s maximum.
  const fs::path many = write(dir / "many.lua", "bws.treadmill.set_speed(0.8, 0.2)\nbws.wait.cycles(40000)\n");
  r = run("check " + many.string() + " --max-duration 3600 --json");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(many.string() + ":2: bws.wait.cycles at "));
  EXPECT_THAT(r.err, HasSubstr(" needs 40000 more cycles, which cannot all come before "));
  EXPECT_THAT(r.err, HasSubstr("past --max-duration 3600 s"));
  const nlohmann::json cyc = nlohmann::json::parse(r.out);
  EXPECT_EQ(cyc["idle_cut"]["cycles"].get<double>(), 40000.0);
  EXPECT_NEAR(cyc["idle_cut"]["wait_ends_s"].get<double>() - cyc["idle_cut"]["wait_seen_s"].get<double>(),
              (20000 - 1) * 0.4, 1e-6);
  EXPECT_EQ(cyc["idle_cut"]["site"], many.string() + ":2");

  // A wait that ends inside the maximum is simulated to its end as before.
  const fs::path inside = write(dir / "inside.lua", "bws.treadmill.set_speed(0.8, 0.2)\nbws.wait.seconds(10)\n");
  r = run("check " + inside.string() + " --max-duration 40");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("ran to the end"));
}

TEST(RunCli, AScriptErrorNamesFileAndLineAndHoldsTheLift) {
  const fs::path dir = fresh_dir("run_error");
  const fs::path p = write(dir / "broken.lua", protocol_after_walking("local x = nil\nprint(x.field)\n"));
  CliResult r = run("check " + p.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr(p.string() + ":5: attempt to index a nil value (local 'x')"));

  r = run("run " + p.string() + " --sim --subject " + (source_dir() / "protocols/subjects/sim-hemi-01.json").string() +
          " --out " + dir.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr(":5: attempt to index a nil value"));
  const fs::path session = last_line(r.out);
  const nlohmann::json m = nlohmann::json::parse(slurp(session / "manifest.json"));
  EXPECT_EQ(m["outcome"], "script_error");
  EXPECT_EQ(m["lift"]["final_safety_state"], "hold");
  // The error on BWS_PROTOCOL, then the supervisor's hold on BWS_SAFETY within two control ticks.
  long long error_us = -1, hold_us = -1;
  // Columns: utime_us, phase_index, phase, kind (6 = KIND_SCRIPT_ERROR), text.
  for (const auto& row : rows(session / "csv/BWS_PROTOCOL.csv"))
    if (row.size() > 4 && row[3] == "6" && error_us < 0) {
      error_us = std::stoll(row[0]);
      EXPECT_THAT(row[4], HasSubstr(":5: attempt to index a nil value"));
    }
  const std::string safety = slurp(session / "csv/BWS_SAFETY.csv");
  EXPECT_THAT(safety, HasSubstr("protocol script error"));
  // Columns: utime_us, state (2 = STATE_HOLD), previous_state, cause, text, limits...
  for (const auto& row : rows(session / "csv/BWS_SAFETY.csv"))
    if (row.size() > 2 && row[1] == "2" && hold_us < 0) hold_us = std::stoll(row[0]);
  ASSERT_GE(error_us, 0);
  ASSERT_GE(hold_us, 0);
  EXPECT_GE(hold_us, error_us);
  EXPECT_LE(hold_us - error_us, 2000) << "hold " << hold_us << " us, script error " << error_us << " us";
}

// Capture segments as docs/lua-api.md describes them: a stop with none open
// does nothing, a start stops the open one (they do not nest), and one still
// open when the protocol ends is stopped with the session.
TEST(RunCli, CaptureSegmentsDoNotNestAndTheLastEndsWithTheSession) {
  const fs::path dir = fresh_dir("run_segments");
  const fs::path p = write(dir / "segments.lua",
                           protocol_after_walking("bws.capture.stop()\nbws.capture.start('a')\nbws.wait.seconds(2)\n"
                                                  "bws.capture.start('b')\nbws.wait.seconds(3)\n"));
  const CliResult r = run("run " + p.string() + " --sim --subject " +
                          (source_dir() / "protocols/subjects/sim-hemi-01.json").string() + " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json m = nlohmann::json::parse(slurp(fs::path(last_line(r.out)) / "manifest.json"));
  ASSERT_EQ(m["segments"].size(), 2u) << m["segments"].dump();
  const nlohmann::json& a = m["segments"][0];
  const nlohmann::json& b = m["segments"][1];
  EXPECT_EQ(a["name"], "a");
  EXPECT_EQ(b["name"], "b");
  EXPECT_NEAR(a["end_s"].get<double>() - a["start_s"].get<double>(), 2.0, 0.011);
  EXPECT_DOUBLE_EQ(b["start_s"].get<double>(), a["end_s"].get<double>());
  EXPECT_GE(b["end_s"].get<double>() - b["start_s"].get<double>(), 3.0 - 0.011);
}

TEST(RunCli, ARunawayLoopIsStoppedByItsBudgetAndTheLiftHolds) {
  const fs::path dir = fresh_dir("run_runaway");
  const fs::path p = write(dir / "spin.lua", protocol_after_walking("local n = 0\nwhile true do n = n + 1 end\n"));
  const CliResult r = run("run " + p.string() + " --sim --subject " +
                          (source_dir() / "protocols/subjects/sim-hemi-01.json").string() + " --out " + dir.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("instruction budget"));
  const nlohmann::json m = nlohmann::json::parse(slurp(fs::path(last_line(r.out)) / "manifest.json"));
  EXPECT_EQ(m["lift"]["final_safety_state"], "hold");
}

TEST(RunCli, HostileScriptsAreContainedWithTheirLine) {
  const fs::path dir = fresh_dir("run_hostile");
  const struct {
    const char* code;
    const char* message;
  } cases[] = {
      {"os.execute('touch /tmp/pwned')", ":1: attempt to index a nil value (global 'os')"},
      {"io.open('/etc/passwd')", ":1: attempt to index a nil value (global 'io')"},
      {"debug.sethook()", ":1: attempt to index a nil value (global 'debug')"},
      {"dofile('/etc/passwd')", ":1: attempt to call a nil value (global 'dofile')"},
      {"local s = string.rep('x', 1 << 30)", "memory"},
      // Deep recursion: the Lua stack grows until the memory cap stops it.
      {"local function f() return f() + 1 end f()", ":1: memory cap of 67108864 bytes exceeded"},
      {"require('../../etc/passwd')", "module name"},
      {"bws.wait.seconds(", ":2: unexpected symbol near <eof>"},
      // Library loops in C, which the instruction hook never sees: a check
      // of each ran for hours (the first for ever); now they are charged.
      {"string.find(string.rep('a', 200000), string.rep('.-', 9) .. 'b')",
       ":1: instruction budget of 4000000 exceeded (string pattern matching and table.insert/remove/move/sort "
       "count toward it)"},
      {"string.find(string.rep('a', 1e7), string.rep('a', 1e5) .. 'b', 1, true)",
       ":1: instruction budget of 4000000 exceeded (string pattern matching"},
      {"for _ = 1, 1e9 do table.move({}, 1, 1e12, 2) end", ":1: instruction budget of 4000000 exceeded (string"},
      // Instructions that each do much C work on big strings: the CPU-time backstop.
      {"local a, b = ('x'):rep(2e7) .. 'a', ('x'):rep(2e7) .. 'b'\nwhile true do local _ = a == b end",
       ":2: the script used more than 5.0 s of CPU time in one step"},
      // Terminal escape sequences in an error text reach the terminal escaped
      // (the raw "\27[2J" cleared the operator's screen), a C1 CSI and a
      // byte that is not UTF-8 too; the rest of the text is kept.
      {"error('a\\27[2Jb\\xc2\\x9bc\\xffd\\ne')", ":1: a\\x1b[2Jb\\xc2\\x9bc\\xffd\\ne"},
      // A NUL no longer ends the text there.
      {"error('before\\0after')", ":1: before\\x00after"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const fs::path p = write(dir / ("hostile" + std::to_string(i++) + ".lua"), std::string(c.code) + "\n");
    const CliResult r = run("check " + p.string() + " --max-duration 30");
    EXPECT_EQ(r.code, 1) << c.code << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.code;
    EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << c.code;
  }
  EXPECT_FALSE(fs::exists("/tmp/pwned"));
  const fs::path p = write(dir / "fine.lua", "bws.wait.seconds(1)\n");
  const CliResult r = run("check " + p.string() + " --script-budget 10");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--script-budget"));
}

TEST(RunCli, BadSubjectFilesAndOptionsAreRefusedWithTheirReason) {
  const fs::path dir = fresh_dir("run_subject");
  const fs::path p = write(dir / "p.lua", "bws.wait.seconds(1)\n");
  const fs::path bad = write(dir / "s.json",
                             "{\"format\": \"bws-subject-1\", \"pseudonym\": \"Jane Doe\", \"height_m\": 1.7, "
                             "\"leg_length_m\": 0.9, \"mass_kg\": 70, \"paretic_side\": \"right\", \"lovett\": \"III\"}");
  CliResult r = run("run " + p.string() + " --sim --subject " + bad.string() + " --out " + dir.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr(bad.string() + ": pseudonym"));
  r = run("run " + p.string() + " --subject " + bad.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("give exactly one of --sim and --hw"));
  r = run("run " + p.string() + " --sim");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--subject SUBJECT.json is required"));
  // A valid subject file the virtual walker cannot stand in for: refused for
  // --sim, naming the file and the limit (a live session takes it: RunHw).
  const fs::path short_legs = write(dir / "short.json",
                                    "{\"format\": \"bws-subject-1\", \"pseudonym\": \"S-07\", \"height_m\": 1.7, "
                                    "\"leg_length_m\": 0.7, \"mass_kg\": 70, \"paretic_side\": \"right\", \"lovett\": \"III\"}");
  r = run("run " + p.string() + " --sim --subject " + short_legs.string() + " --out " + dir.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr(short_legs.string() + ": the virtual walker cannot stand in for this body: "
                               "Anthropometrics.leg_ratio = 0.411765 is outside 0.44 .. 0.6 (a live session, --hw, takes it)"));
  const fs::path grade_two = write(dir / "grade2.json",
                                   "{\"format\": \"bws-subject-1\", \"pseudonym\": \"S-08\", \"height_m\": 1.7, "
                                   "\"leg_length_m\": 0.9, \"mass_kg\": 70, \"paretic_side\": \"right\", \"lovett\": \"II\"}");
  r = run("run " + p.string() + " --sim --subject " + grade_two.string() + " --out " + dir.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr(grade_two.string() + ": lovett II: the virtual walker models Lovett III and IV"));
}

TEST(RunCli, ARealTimePriorityIsCheckedBeforeTheSession) {
  const fs::path dir = fresh_dir("run_rt_priority");
  const fs::path p = write(dir / "p.lua", "bws.wait.seconds(1)\n");
  const std::string subject = (fs::path(std::getenv("BWS_SOURCE_DIR")) / "protocols/subjects/sim-hemi-01.json").string();
  const std::string head = "run " + p.string() + " --sim --subject " + subject + " --out " + dir.string();
  CliResult r = run(head + " --realtime --rt-priority 99");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("run: --rt-priority must be 0 (as started) or 1-98, got 99"));
  r = run(head + " --rt-priority 20");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("run: --rt-priority 20 goes with --hw or --realtime"));
  r = run(head + " --realtime --rt-priority high");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("run: --rt-priority expects an integer, got 'high'"));
  size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1u) << "no session folder: every refusal came before the session";
  // 0 in a batch run is "as started", which a batch run is anyway.
  r = run(head + " --rt-priority 0");
  EXPECT_EQ(r.code, 0) << r.err;
  const nlohmann::json manifest = nlohmann::json::parse(slurp(fs::path(last_line(r.out)) / "manifest.json"));
  EXPECT_FALSE(manifest.contains("scheduling")) << "a batch run has no deadlines to record the scheduling of";
}

// A study kept in its own repository (protocols/ and scripts/ side by side)
// runs the modules of that repository, the ones approve and verify hash, not
// the engine's scripts/lib.
TEST(RunCli, AProtocolRequiresTheModulesOfItsOwnRepository) {
  const fs::path repo = fresh_dir("own_repo");
  write(repo / "scripts/lib/site_plan.lua", "return { minutes = function() return 0.05 end }\n");
  const fs::path p = write(repo / "protocols/site.lua",
                           "local plan = require 'site_plan'\n"
                           "bws.protocol.log('site plan ' .. plan.minutes())\n"
                           "bws.wait.seconds(plan.minutes() * 60)\n");
  const CliResult r = run("check " + p.string() + " --keep " + (repo / "out").string());
  EXPECT_EQ(r.code, 0) << r.err;
  // Outside any repository, require reads the engine's scripts/lib.
  const fs::path loose = write(fresh_dir("loose") / "site.lua", "local plan = require 'site_plan'\n");
  const CliResult l = run("check " + loose.string());
  EXPECT_EQ(l.code, 1);
  EXPECT_THAT(l.err, HasSubstr("module 'site_plan' not found"));
}

TEST(RunCli, TheShippedProtocolsVerify) {
  for (const char* f : {"protocols/vcha_study.lua", "protocols/examples/blend_study.lua"}) {
    const CliResult r = run("protocol verify " + (source_dir() / f).string());
    EXPECT_EQ(r.code, 0) << f << ": " << r.out << r.err;
  }
}

TEST(RunCli, ClinicModeRunsOnlyAnApprovedUnchangedProtocol) {
  // A repository of our own with the test key trusted (the real one trusts only its approvers).
  const fs::path root = fresh_dir("run_clinic");
  for (const char* f : {"test-key.key", "test-key.pub"}) {
    fs::create_directories(root / "protocols/keys");
    fs::copy_file(source_dir() / "tests/approval/keys" / f, root / "protocols/keys" / f);
  }
  fs::create_directories(root / "scripts/lib");
  const fs::path p = write(root / "protocols/short.lua", protocol_after_walking(""));
  const std::string subject = (source_dir() / "protocols/subjects/sim-hemi-01.json").string();
  const std::string run_clinic = "run " + p.string() + " --sim --clinic --subject " + subject + " --out " +
                                 (root / "sessions").string();

  CliResult r = run(run_clinic);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("clinic mode refuses"));
  EXPECT_FALSE(fs::exists(root / "sessions")) << "nothing may start before the check";

  r = run("protocol approve " + p.string() + " --key test-key");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run(run_clinic);
  EXPECT_EQ(r.code, 0) << r.err;

  write(p, protocol_after_walking("-- one more line\n"));
  r = run(run_clinic);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("clinic mode refuses"));
}

TEST(RunCli, InABatchRunTheSessionWaitsForASlowScriptCall) {
  // As fast as possible the session waits for every script step, so a slow
  // call costs wall time only: no session time passes and nothing holds.
  const fs::path dir = fresh_dir("run_slow_call");
  const fs::path p = write(dir / "slow.lua", protocol_after_walking("bws.capture.mark('before')\n" +
                                                                     slow_library_call(100) +
                                                                     "bws.capture.mark('after')\nbws.wait.seconds(1)\n"));
  const CliResult r = run("run " + p.string() + " --sim --subject " +
                          (source_dir() / "protocols/subjects/sim-hemi-01.json").string() + " --out " + dir.string() +
                          " --script-budget 1e15");
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path session = last_line(r.out);
  const nlohmann::json m = nlohmann::json::parse(slurp(session / "manifest.json"));
  EXPECT_EQ(m["outcome"], "completed");
  EXPECT_EQ(m["lift"]["final_safety_state"], "normal");
  EXPECT_EQ(m["protocol"]["instruction_budget"], 1000000000000000ULL);  // what a replay --script will use
  long long before_us = -1, after_us = -1;
  // Columns: utime_us, phase_index, phase, kind (2 = KIND_MARK), text.
  for (const auto& row : rows(session / "csv/BWS_PROTOCOL.csv")) {
    if (row.size() > 4 && row[3] == "2" && row[4] == "before") before_us = std::stoll(row[0]);
    if (row.size() > 4 && row[3] == "2" && row[4] == "after") after_us = std::stoll(row[0]);
  }
  ASSERT_GT(before_us, 0);
  EXPECT_EQ(after_us, before_us);
}
