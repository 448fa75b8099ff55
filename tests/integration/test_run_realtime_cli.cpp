// `bws run --realtime` with a protocol stuck in a library call that the
// instruction hook cannot interrupt (DESIGN.md §7, issue 5 §6): the script
// runs on its own thread, the control loop keeps ticking, and the
// supervisor's script watchdog holds the lift within its timeout (50 ms)
// plus the tick it is seen on. Assertions are in session time (the log's
// utime), which a loaded machine can only stretch, never shorten. A real-time
// session: this binary runs alone (SERIAL).
#include "cli_runner.hpp"

#include <gmock/gmock.h>
#include <nlohmann/json.hpp>

#include <cstdlib>

using namespace bws_cli;
using ::testing::HasSubstr;

namespace {

fs::path source_dir() { return fs::path(std::getenv("BWS_SOURCE_DIR")); }

// A library call that runs long: a string pattern that backtracks, O(n^4):
// about 0.7 s of wall time for n = 100 here, 25 s for n = 200. Pattern steps
// count toward the instruction budget, so these runs raise it out of the way
// (kBudgetOutOfTheWay) to stand for any call the session cannot interrupt.
const std::string kBudgetOutOfTheWay = " --script-budget 1e15";
std::string slow_library_call(int n) {
  return "string.find(string.rep('a', " + std::to_string(n) + "), string.rep('a-', 4) .. 'b')\n";
}

std::string walk_then(const std::string& body) {
  return "bws.protocol.phase('walk')\nbws.treadmill.set_speed(0.8, 0.2)\nbws.wait.seconds(2)\n" + body;
}

CliResult run_realtime(const fs::path& protocol, const fs::path& dir, const std::string& extra = "") {
  return run("run " + protocol.string() + " --sim --realtime --subject " +
             (source_dir() / "protocols/subjects/sim-hemi-01.json").string() + " --out " + dir.string() + extra);
}

}  // namespace

TEST(RunRealtime, AScriptStuckInALibraryCallIsHeldByTheSupervisorWhileTheLoopTicks) {
  const fs::path dir = fresh_dir("run_realtime_stuck");
  const fs::path p = write(dir / "stuck.lua", walk_then("bws.capture.mark('before')\n" + slow_library_call(100) +
                                                        "bws.capture.mark('after')\nbws.wait.seconds(1)\n"));
  const CliResult r = run_realtime(p, dir, kBudgetOutOfTheWay);
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path session = last_line(r.out);
  const nlohmann::json m = nlohmann::json::parse(slurp(session / "manifest.json"));
  EXPECT_EQ(m["outcome"], "completed");  // the script came back and ended
  EXPECT_EQ(m["lift"]["final_safety_state"], "hold");  // a hold waits for the operator's resume

  long long before_us = -1, after_us = -1;
  // Columns: utime_us, phase_index, phase, kind (2 = KIND_MARK), text.
  for (const auto& row : rows(session / "csv/BWS_PROTOCOL.csv")) {
    if (row.size() > 4 && row[3] == "2" && row[4] == "before") before_us = std::stoll(row[0]);
    if (row.size() > 4 && row[3] == "2" && row[4] == "after") after_us = std::stoll(row[0]);
  }
  ASSERT_GT(before_us, 0);
  // The loop went on while the script was inside the call.
  EXPECT_GE(after_us - before_us, 100000) << "the session did not tick during the call";

  // The first hold: the script watchdog, 50 ms after the step that made the
  // call was handed to the script (at or before the mark), seen on the next tick.
  long long hold_us = -1;
  std::string hold_text;
  // Columns: utime_us, state (2 = STATE_HOLD), previous_state, cause (5 = CAUSE_SCRIPT_ERROR), text, limits...
  for (const auto& row : rows(session / "csv/BWS_SAFETY.csv"))
    if (row.size() > 4 && row[1] == "2" && hold_us < 0) {
      hold_us = std::stoll(row[0]);
      EXPECT_EQ(row[3], "5");
      hold_text = row[4];
    }
  ASSERT_GT(hold_us, 0);
  EXPECT_THAT(hold_text, HasSubstr("protocol host silent"));
  EXPECT_GT(hold_us, before_us);
  EXPECT_LE(hold_us - before_us, 50000 + 2 * 1000) << "hold " << hold_us << " us, call from " << before_us << " us";
  EXPECT_LT(hold_us, after_us);
}

TEST(RunRealtime, AScriptInsideOneCallLongerThanItsStallLimitIsStoppedAsFailed) {
  const fs::path dir = fresh_dir("run_realtime_stalled");
  const fs::path p = write(dir / "stalled.lua", walk_then(slow_library_call(200)));
  CliResult r = run_realtime(p, dir, " --script-stall-limit 1" + kBudgetOutOfTheWay);
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr(p.string() + ": the script has been inside one call for more than 1 s of wall time "
                               "and was stopped"));
  const fs::path session = last_line(r.out);
  const nlohmann::json m = nlohmann::json::parse(slurp(session / "manifest.json"));
  EXPECT_EQ(m["outcome"], "script_error");
  EXPECT_EQ(m["lift"]["final_safety_state"], "hold");
  // The session did not wait for the call: the stall is reported at once, and
  // the call itself is ended later by the sandbox's CPU-time backstop (5 s).
  EXPECT_THAT(slurp(session / "csv/BWS_PROTOCOL.csv"),
              HasSubstr("the script has been inside one call for more than 1 s of wall time and was stopped"));
  r = run_realtime(p, dir, " --script-stall-limit 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--script-stall-limit"));
}
