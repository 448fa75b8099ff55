// `bws replay` through the real program: a recorded session replayed as it
// was, steered by another protocol, and the errors a user can run into.
#include "cli_runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace {

using namespace bws_cli;
using ::testing::HasSubstr;

int count_mode(const fs::path& session, int mode) {
  std::istringstream in(slurp(session / "csv" / "BWS_LIFT_CMD.csv"));
  std::string line;
  std::getline(in, line);
  int n = 0;
  while (std::getline(in, line)) n += std::stoi(line.substr(line.find(',') + 1)) == mode;
  return n;
}

// A 12 s constant-BWS session, recorded once for the tests below.
const fs::path& recorded() {
  static const fs::path dir = [] {
    const fs::path out = fresh_dir("replay_rec");
    const CliResult r = run("simulate --lift constant --support-ratio 0.3 --duration 12 --seed 9 --out " + out.string());
    if (r.code != 0) throw std::runtime_error("simulate failed: " + r.err);
    return fs::path(last_line(r.out));
  }();
  return dir;
}

TEST(ReplayCli, ReplaysASessionIntoANewOneAndSaysWhere) {
  const fs::path out = fresh_dir("replay_out");
  const CliResult r = run("replay " + recorded().string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("replayed 1200 samples of " + (recorded() / "events.lcmlog").string()));
  EXPECT_THAT(r.out, HasSubstr("lift: recorded plant"));
  EXPECT_THAT(r.out, HasSubstr("outcome: completed after 12.0 s"));
  const fs::path session = last_line(r.out);
  EXPECT_EQ(session.parent_path(), fs::absolute(out));
  EXPECT_EQ(slurp(session / "csv" / "BWS_GAIT_CYCLE.csv"), slurp(recorded() / "csv" / "BWS_GAIT_CYCLE.csv"));
  EXPECT_THAT(r.err, HasSubstr("replay 100/100"));  // the progress bar's last line
  // The new session verifies like any other.
  const CliResult v = run("sessions verify " + session.string());
  EXPECT_EQ(v.code, 0) << v.out;
}

TEST(ReplayCli, AScriptSteersTheReplayInsteadOfTheRecordedRequests) {
  const fs::path dir = fresh_dir("replay_script");
  const fs::path script = write(dir / "vcha.lua",
                                "bws.protocol.phase(\"vcha\")\n"
                                "bws.lift.set_mode(\"vcha\")\n"
                                "bws.wait.seconds(4)\n");
  const CliResult r = run("replay " + recorded().string() + " --script " + script.string() + " --out " +
                          (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path session = last_line(r.out);
  EXPECT_GT(count_mode(session, 2), 300);  // MODE_VCHA (100 Hz): the script's 4 s of it
  EXPECT_EQ(count_mode(recorded(), 2), 0);  // the recording never left constant BWS
  const auto m = nlohmann::json::parse(slurp(session / "manifest.json"));
  EXPECT_EQ(m["protocol"]["path"], script.string());
  EXPECT_EQ(m["replay"]["driver"], "script");
}

// A replay with --script runs it under the instruction budget the recorded
// session gave its protocol (`bws run --script-budget`, in the manifest), so
// that a script the session ran is not stopped in its replay, nor the reverse.
TEST(ReplayCli, AScriptRunsUnderTheRecordedSessionsBudget) {
  const fs::path dir = fresh_dir("replay_budget");
  // About 300 000 instructions in one step.
  const fs::path script = write(dir / "busy.lua", "local n = 0\nfor i = 1, 100000 do n = n + i end\nbws.wait.seconds(1)\n");
  nlohmann::json m = nlohmann::json::parse(slurp(recorded() / "manifest.json"));
  m["protocol"] = {{"path", "busy.lua"}, {"instruction_budget", 100000}};
  fs::create_directories(dir / "rec");
  fs::copy_file(recorded() / "events.lcmlog", dir / "rec" / "events.lcmlog");
  std::ofstream(dir / "rec" / "manifest.json") << m.dump(1);
  const std::string replay = "replay " + (dir / "rec").string() + " --script " + script.string() + " --out " +
                             (dir / "out").string();
  CliResult r = run(replay);
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr(script.string() + ":2: instruction budget of 100000 exceeded"));
  r = run(replay + " --script-budget 1e6");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(fs::path(last_line(r.out)) / "manifest.json"))["protocol"]["instruction_budget"],
            1000000);
  m["protocol"]["instruction_budget"] = "lots";
  std::ofstream(dir / "rec" / "manifest.json") << m.dump(1);
  r = run(replay);
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("manifest.json: protocol.instruction_budget must be a number, got \"lots\""));
  r = run("replay " + recorded().string() + " --script-budget 1e6");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("replay: --script-budget goes with --script"));
}

TEST(ReplayCli, ResimulatingReproducesTheRecordingExactly) {
  const CliResult r = run("replay " + recorded().string() + " --resimulate --out " + fresh_dir("replay_resim").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("lift: resimulated plant"));
  const fs::path session = last_line(r.out);
  for (const char* ch : {"BWS_LIFT_CMD", "BWS_FORCE", "BWS_LIFT_STATE", "BWS_SAFETY"})
    EXPECT_EQ(slurp(session / "csv" / (std::string(ch) + ".csv")), slurp(recorded() / "csv" / (std::string(ch) + ".csv")))
        << ch;
}

TEST(ReplayCli, BadInputIsRefusedWithItsReason) {
  const fs::path dir = fresh_dir("replay_bad");
  CliResult r = run("replay " + (dir / "nothing").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr((dir / "nothing").string() + ": no such log"));
  r = run("replay " + recorded().string() + " --model a.bwsm --no-model");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("replay: give at most one of --model and --no-model"));
  const fs::path broken = write(dir / "broken" / "manifest.json", "{ not json");
  fs::copy_file(recorded() / "events.lcmlog", dir / "broken" / "events.lcmlog");
  r = run("replay " + (dir / "broken").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr(broken.string() + ": not valid JSON"));
  write(dir / "empty" / "events.lcmlog", "");
  r = run("replay " + (dir / "empty" / "events.lcmlog").string() + " --subject " +
          (fs::path(std::getenv("BWS_SOURCE_DIR")) / "protocols/subjects/sim-hemi-01.json").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("events.lcmlog: no IMU samples (BWS_IMU) to replay"));
}

// A manifest entry of the wrong type is named with its place, not taken for
// its default (a rate_hz of "x" used to replay at 100 Hz) nor reported as
// nlohmann's "type must be string, but is number".
TEST(ReplayCli, AManifestEntryOfTheWrongTypeIsNamed) {
  const fs::path dir = fresh_dir("replay_types");
  const nlohmann::json good = nlohmann::json::parse(slurp(recorded() / "manifest.json"));
  struct Case {
    std::vector<std::string> pointer;
    nlohmann::json value;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"model", "path"}, 5, "manifest.json: model.path must be a string, got 5"},
      {{"parameters", "rate_hz"}, "x", "manifest.json: parameters.rate_hz must be a number, got \"x\""},
      {{"device_config", "source"}, 7, "manifest.json: device_config.source must be a string, got 7"},
      {{"seed"}, -3, "manifest.json: seed must be a non-negative integer, got -3"},
  };
  int k = 0;
  for (const Case& c : cases) {
    nlohmann::json m = good;
    nlohmann::json* at = &m;
    for (size_t i = 0; i + 1 < c.pointer.size(); ++i) at = &(*at)[c.pointer[i]];
    (*at)[c.pointer.back()] = c.value;
    const fs::path d = dir / std::to_string(k++);
    fs::create_directories(d);
    fs::copy_file(recorded() / "events.lcmlog", d / "events.lcmlog");
    std::ofstream(d / "manifest.json") << m.dump(1);
    const CliResult r = run("replay " + d.string() + " --out " + (dir / "out").string());
    EXPECT_EQ(r.code, 1) << c.message;
    EXPECT_THAT(r.err, HasSubstr(c.message));
  }
}

}  // namespace
