// bws replay: the engine driven from a recorded log into a new session
// (engine/session/replay/replay.hpp says what is recomputed and what is not).
#include "app/cli.hpp"
#include "app/protocol_modules.hpp"
#include "app/commands.hpp"
#include "app/progress.hpp"
#include "core/error.hpp"
#include "core/subject_file.hpp"
#include "hardware/sim/sim_rig.hpp"
#include "session/protocol/script_session.hpp"
#include "session/replay/replay.hpp"
#include "session/supervisor/shutdown.hpp"
#include "core/sha256.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

namespace bws::app {
namespace {

namespace fs = std::filesystem;

lua::SubjectInfo script_subject(const nlohmann::json& s) {
  lua::SubjectInfo i;
  i.pseudonym = s.value("pseudonym", "");
  i.height_m = s.value("height_m", 0.0);
  i.leg_length_m = s.value("leg_length_m", 0.0);
  i.mass_kg = s.value("mass_kg", 0.0);
  i.paretic_side = s.value("paretic_side", "none");
  i.lovett = s.value("lovett", "");
  return i;
}

}  // namespace

int cmd_replay(const std::vector<std::string>& argv) {
  const Args args(
      "replay",
      "Drives the engine from a recorded log as fast as possible and writes a new session (the last\n"
      "line printed). LOG is a session folder, its events.lcmlog, or a file lcm-logger wrote. The\n"
      "standing calibration, joint angles, gait cycles, CoM predictions and lift commands are\n"
      "recomputed from the recorded IMU, insole, belt, load-cell and drive streams; the recorded\n"
      "requests (strategy, r, beta, belt speed, phases, capture segments) steer it unless --script\n"
      "gives a protocol. --resimulate runs the simulated plant again on the recorded pelvis path, so\n"
      "its forces answer the replayed commands. Same log and options: same output.",
      {
          {"script", "PROTOCOL.lua", "a protocol steering the replay instead of the recorded requests", ""},
          {"model", "PATH", "CoM-height LSTM (default: the recorded one, checked against its hash)", ""},
          {"no-model", "", "replay without CoM estimation", ""},
          {"resimulate", "", "re-run the simulated plant (lift, harness, load cell, belt) too", ""},
          {"subject", "SUBJECT.json", "the subject's body, for a log without a manifest (or to override it)", ""},
          {"out", "DIR", "where the new session folder goes", "./sessions"},
          {"no-csv", "", "write no csv/ folder (faster batch replays); `bws export SESSION --csv` makes it later", ""},
          {"script-budget", "N", "with --script: Lua instructions per step or callback (default: the recorded "
                                 "session's, else 4000000)", ""},
      },
      {"LOG"}, argv);
  if (args.print_help_if_requested()) return 0;
  if (args.has("model") && args.flag("no-model")) throw UsageError("replay: give at most one of --model and --no-model");

  replay::ReplayRequest r;
  fs::path log = args.positional(0);
  if (fs::is_directory(log)) log /= "events.lcmlog";
  if (!fs::exists(log)) throw Error(log.string() + ": no such log");
  r.log_path = log.string();
  r.manifest = replay::manifest_next_to(r.log_path, &r.manifest_path);
  if (args.has("subject")) r.subject = load_subject_file(args.str("subject"));
  r.model_path = args.str("model");
  if (!r.model_path.empty() && !std::ifstream(r.model_path)) throw Error(r.model_path + ": cannot read the model");
  r.no_model = args.flag("no-model");
  r.resimulate = args.flag("resimulate");
  r.sim_plant = sim::make_sim_rig;
  r.out_dir = args.str("out");
  r.write_csv = !args.flag("no-csv");

  std::unique_ptr<session::ScriptSession> script;
  if (args.has("script")) {
    const std::string path = args.str("script");
    if (!std::ifstream(path)) throw Error(path + ": cannot read the protocol file");
    session::ScriptSessionOptions so;
    so.protocol_path = path;
    so.sandbox.lib_dir = protocol_lib_dir(path);
    so.subject = script_subject(replay::recorded_subject(r));
    // The recorded session's budget, so that the script meets the same limit.
    constexpr double lo = lua::SandboxOptions::kMinInstructionBudget, hi = lua::SandboxOptions::kMaxInstructionBudget;
    so.sandbox.instruction_budget = args.has("script-budget")
                                        ? static_cast<uint64_t>(args.number_in("script-budget", lo, hi))
                                        : replay::recorded_script_budget(r, so.sandbox.instruction_budget, lo, hi);
    script = std::make_unique<session::ScriptSession>(so);
    r.script = script.get();
    r.script_manifest = {{"path", path},
                         {"sha256", file_sha256_hex(path)},
                         {"clinic", false},
                         {"instruction_budget", so.sandbox.instruction_budget}};
  } else if (args.has("script-budget")) {
    throw UsageError("replay: --script-budget goes with --script (the recorded requests run no script)");
  }

  ProgressBar bar("replay", 10);
  r.on_progress = [&bar](double fraction, double t_s) {
    char detail[48];
    std::snprintf(detail, sizeof detail, "session %.0f s", t_s);
    bar.update(static_cast<int>(fraction * 100.0), 100, detail);
  };
  supervisor::install_shutdown_handlers();  // SIGINT/SIGTERM: hold, then end the new session cleanly
  const replay::ReplayResult res = replay::run_replay(r);
  bar.update(100, 100, "done");
  bar.finish();

  const auto& st = res.source;
  std::printf("replayed %lld samples of %s (%lld with no IMU data, %lld sensor readings missing or flagged)\n",
              static_cast<long long>(st.samples), r.log_path.c_str(), static_cast<long long>(st.gap_samples),
              static_cast<long long>(st.invalid_sensor_samples));
  std::printf("cycles: %d right, %d left; predictions: %d%s\n", res.summary.cycles[0], res.summary.cycles[1],
              res.summary.predictions, res.lift ? (r.resimulate ? "; lift: resimulated plant" : "; lift: recorded plant")
                                                : "; no lift");
  for (const auto& issue : res.issues) std::fprintf(stderr, "bws replay: %s\n", issue.c_str());
  if (script && !script->error().empty())
    std::fprintf(stderr, "bws replay: script error: %s (the lift held, the session ended)\n", script->error().c_str());
  std::printf("outcome: %s after %.1f s\n", res.summary.outcome.c_str(), res.summary.duration_s);
  std::printf("%s\n", fs::absolute(res.summary.session_dir).lexically_normal().c_str());
  return script && !script->error().empty() ? 1 : 0;
}

}  // namespace bws::app
