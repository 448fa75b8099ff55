// bws run / bws check: a protocol script driving a session (DESIGN.md §7).
// `run` is the study session (`--sim`: the virtual walker and the simulated
// plant); `check` runs a protocol against the simulator as fast as possible
// before anyone is in the harness, and says whether it ends and whether any
// request went outside the envelope.
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/console_option.hpp"
#include "app/protocol_modules.hpp"
#include "app/real_time_option.hpp"
#include "app/subject_walker.hpp"
#include "approval/approval.hpp"
#include "core/clock.hpp"
#include "core/device_config.hpp"
#include "core/error.hpp"
#include "core/subject_file.hpp"
#include "hardware/can/bus_spec.hpp"
#include "hardware/live/live_rig.hpp"
#include "hardware/sim/sim_rig.hpp"
#include "session/console/composite_driver.hpp"
#include "session/console/console_driver.hpp"
#include "session/lift/gains_file.hpp"
#include "session/protocol/script_session.hpp"
#include "session/simulation/simulate.hpp"
#include "session/supervisor/shutdown.hpp"
#include "core/sha256.hpp"
#include "core/text.hpp"

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <pthread.h>
#include <sched.h>

namespace bws::app {
namespace {

namespace fs = std::filesystem;

// The subject `bws check` walks when none is given: a virtual hemiplegic
// subject, Lovett III on the right (protocols/subjects/sim-hemi-01.json).
SubjectFile default_check_subject() {
  SubjectFile s;
  s.source = "built-in SIM-HEMI-01";
  s.pseudonym = "SIM-HEMI-01";
  s.height_m = 1.70;
  s.leg_length_m = 0.90;
  s.mass_kg = 70.0;
  s.paretic_side = Side::Right;
  s.lovett = 3;
  return s;
}

lua::SubjectInfo script_subject(const SubjectFile& s) {
  lua::SubjectInfo i;
  i.pseudonym = s.pseudonym;
  i.height_m = s.height_m;
  i.leg_length_m = s.leg_length_m;
  i.mass_kg = s.mass_kg;
  i.paretic_side = !s.paretic_side ? "none" : side_word(*s.paretic_side);
  i.lovett = s.paretic_side ? lovett_roman(s.lovett) : "";
  return i;
}

struct ProtocolRun {
  std::string protocol, device_path, model_path, gains_path, out_dir;
  SubjectFile subject;
  uint64_t seed = 1;
  double max_duration_s = 4 * 3600.0;
  double recalibration_s = 1800.0;
  bool clinic = false;
  lua::ModuleVerifier verifier;
  bool realtime = false;      // pace on the wall clock (default: as fast as possible)
  double stall_limit_s = 10.0;  // a script inside one call this long (wall) is stopped
  uint64_t script_budget = lua::SandboxOptions{}.instruction_budget;  // per step or callback
  bool console = false;       // also drive the session from `bws console`
  std::string console_path;   // "" = SESSION_DIR/console.sock
  // --hw: the live rig on this bus (device_path is then the --hw device config).
  std::optional<can::BusSpec> hw_bus;
  std::string scheduling;  // a real-time session's control thread, for the manifest
  bool check = false;      // `bws check`: a protocol waiting past the maximum duration is cut there
  bool write_csv = true;   // false: the session folder gets no csv/ (a check's folder that is thrown away)
};

struct ProtocolResult {
  session::SimulateSummary summary;
  nlohmann::json report;
  std::string error;
  bool finished = false;
};

ProtocolResult run_protocol(const ProtocolRun& p) {
  if (!std::ifstream(p.protocol)) throw Error(p.protocol + ": cannot read the protocol file");
  SimClock sim_clock;
  SteadyClock wall_clock;
  session::SimulateOptions o;
  o.walker = walker_for(p.subject, p.hw_bus ? WalkerUse::SessionOnly : WalkerUse::Simulated);
  o.seed = p.seed;
  o.duration_s = p.max_duration_s;
  o.out_dir = p.out_dir;
  o.kind = "run";
  o.model_path = p.model_path;
  o.realtime = p.realtime;
  o.cut_when_idle_past_end = p.check;
  o.write_csv = p.write_csv;
  session::LiftSessionOptions lift;
  lift.strategy = session::Strategy::ConstantBws;
  lift.support_ratio = p.subject.lovett == 3 ? 0.4 : 0.2;  // until the protocol says otherwise (paper: III 40 %, IV 20 %)
  if (!p.device_path.empty()) lift.device = load_device_config(p.device_path);
  if (!p.gains_path.empty()) lift.gains = session::read_gains_file(p.gains_path);
  lift.make_plant = sim::make_sim_rig;
  // On the real rig the samples come from the IMUs on the bus and the plant
  // is the rig itself, on the wall clock.
  std::unique_ptr<live::LiveImuSource> live_imus;
  if (p.hw_bus) {
    live_imus = std::make_unique<live::LiveImuSource>(o.walker.stand_s, p.subject.leg_length_m);
    lift.make_plant = live::live_rig_factory(*p.hw_bus, wall_clock, *live_imus);
    o.source = live_imus.get();
  }
  o.lift = lift;
  o.manifest_extra = {
      {"protocol",
       {{"path", p.protocol}, {"sha256", file_sha256_hex(p.protocol)}, {"clinic", p.clinic},
        {"instruction_budget", p.script_budget}}},
      {"subject",
       {{"pseudonym", p.subject.pseudonym}, {"height_m", p.subject.height_m}, {"leg_length_m", p.subject.leg_length_m},
        {"mass_kg", p.subject.mass_kg}, {"paretic_side", script_subject(p.subject).paretic_side},
        {"lovett", script_subject(p.subject).lovett}}}};
  if (!p.device_path.empty())
    o.manifest_extra["device_config_sha256"] = file_sha256_hex(p.device_path);
  if (p.hw_bus) o.manifest_extra["hardware"] = {{"bus", can::to_string(*p.hw_bus)}};
  if (!p.scheduling.empty()) o.manifest_extra["scheduling"] = p.scheduling;

  session::ScriptSessionOptions so;
  so.protocol_path = p.protocol;
  so.subject = script_subject(p.subject);
  so.clinic = p.clinic;
  so.recalibration_s = p.recalibration_s;
  // In real time the control loop never waits for the script (a stuck one
  // goes silent and the supervisor holds); a batch run waits for every step.
  so.pacing = p.realtime ? session::ScriptPacing::Free : session::ScriptPacing::Lockstep;
  so.stall_limit_s = p.stall_limit_s;
  so.sandbox.instruction_budget = p.script_budget;
  so.sandbox.verifier = p.verifier;
  so.sandbox.lib_dir = protocol_lib_dir(p.protocol);
  session::ScriptSession script(so);
  o.driver = &script;
  // With a console both drive; the protocol decides the end.
  std::unique_ptr<console::ConsoleDriver> con;
  std::unique_ptr<console::CompositeDriver> both;
  if (p.console) {
    console::ConsoleOptions co;
    co.socket_path = p.console_path;
    co.subject = so.subject;
    co.protocol = p.protocol;
    co.clinic = p.clinic;
    co.sandbox = so.sandbox;
    co.own_thread = p.realtime;  // as the protocol script: a real-time loop never waits for a command
    co.on_listening = [](const std::string& path) {
      std::printf("console: %s (bws console %s)\n", path.c_str(), path.c_str());
      std::fflush(stdout);
    };
    con = std::make_unique<console::ConsoleDriver>(co);
    con->host().share_belt_with(script.host());  // one belt request at a time
    both = std::make_unique<console::CompositeDriver>(script, *con);
    o.driver = both.get();
  }

  Clock& clock = p.realtime ? static_cast<Clock&>(wall_clock) : static_cast<Clock&>(sim_clock);
  ProtocolResult r;
  r.summary = session::run_simulation(o, clock, std::time(nullptr));
  r.report = script.report();
  r.error = script.error();
  r.finished = script.script_finished();
  return r;
}

std::vector<OptionSpec> common_options() {
  return {
      {"device", "FILE.json", "device config; default: the reference lift (hardware/devices/reference_lift.json)", ""},
      {"model", "PATH", "CoM-height LSTM for VCHA and the blend", BWS_DEFAULT_MODEL},
      {"gains", "GAINS.json", "controller gains from `bws identify`", ""},
      {"seed", "N", "seed of every random draw", "1"},
      {"script-stall-limit", "S", "with --realtime: stop the protocol as failed when it has been inside one step or "
                                  "callback for this long (wall time; only a library call can take that long)", "10"},
      {"script-budget", "N", "Lua instructions the protocol may use in one step or callback (string pattern matching "
                             "and table.insert/remove/move/sort count toward it); a script over it is stopped as "
                             "failed", "4000000"},
  };
}

void fill_common(const Args& args, ProtocolRun& p) {
  p.protocol = args.positional(0);
  p.device_path = args.str("device");
  p.model_path = args.str("model");
  if (!args.has("model") && !std::ifstream(p.model_path)) p.model_path.clear();  // a tree without the shipped model
  p.gains_path = args.str("gains");
  const long seed = args.integer("seed");
  if (seed < 0) throw UsageError(args.command() + ": --seed must be >= 0, got " + args.str("seed"));
  p.seed = static_cast<uint64_t>(seed);
  p.stall_limit_s = args.number_in("script-stall-limit", 0.1, 3600.0);
  p.script_budget = static_cast<uint64_t>(args.number_in("script-budget", lua::SandboxOptions::kMinInstructionBudget,
                                                         lua::SandboxOptions::kMaxInstructionBudget));
}

// --rt-priority's default: 80 on the rig (docs/faults.md "Loop" measures that
// set-up), unless the process was started real time (chrt): then as started.
int default_rt_priority(bool hw) {
  constexpr int kRigPriority = 80;
  if (!hw) return 0;
  int policy = SCHED_OTHER;
  sched_param param{};
  pthread_getschedparam(pthread_self(), &policy, &param);
  return policy == SCHED_FIFO || policy == SCHED_RR ? 0 : kRigPriority;
}

void print_phases(const nlohmann::json& report) {
  for (const auto& ph : report["phases"])
    std::printf("  phase %-24s start %8.1f s  %7.1f s  %4d cycles\n", terminal_safe(ph["name"].get<std::string>()).c_str(),
                ph["start_s"].get<double>(), ph["duration_s"].get<double>(), ph["cycles"].get<int>());
  for (const auto& c : report["clipped"])
    std::printf("  clipped at %.1f s: %s %g -> %g (%s)\n", c["t_s"].get<double>(), c["command"].get<std::string>().c_str(),
                c["requested"].get<double>(), c["granted"].get<double>(), c["limit"].get<std::string>().c_str());
}

}  // namespace

int cmd_run(const std::vector<std::string>& argv) {
  std::vector<OptionSpec> specs = {
      {"subject", "SUBJECT.json", "the subject file (pseudonym, height, leg length, mass, paretic side, Lovett level)", ""},
      {"sim", "", "run against the virtual walker and the simulated plant", ""},
      {"hw", "DEVICE.json", "run on the real rig with this device config: the lift, treadmill, load cell and IMUs "
                            "on the CAN bus it names (implies --realtime; docs/hardware.md)", ""},
      {"bus", "SPEC", "with --hw: the bus, socketcan:IFACE or udp:BASE[:SLOT] (`bws sim-rig`); default: "
                      "socketcan:<can.interface of the device config>", ""},
      {"clinic", "", "clinic mode: refuse, before anything moves, a protocol that does not verify "
                     "(`bws protocol verify`) or a model / device config other than the pinned ones", ""},
      {"out", "DIR", "where the session folder goes", "./sessions"},
      {"max-duration", "S", "end the session after this much session time if the protocol is still running", "14400"},
      {"recalibrate-every", "MIN", "prompt an IMU recalibration (BWS_PROTOCOL) after this many minutes of walking "
                                   "since the last (the paper: 30)", "30"},
      {"realtime", "", "pace the session on the wall clock (default: as fast as possible)", ""},
      {"rt-priority", "N", "with --hw or --realtime: run the control thread SCHED_FIFO at N (1-98) with memory "
                           "locked; 0 keeps the scheduling it was started with. Default with --hw: 80, unless "
                           "started real time (chrt); otherwise 0 (docs/hardware.md)", ""},
      {"console", "PATH", "also take commands from `bws console` on this owner-only socket; a bare --console "
                          "means SESSION_DIR/console.sock (docs/console.md)", ""},
  };
  for (auto& s : common_options()) specs.push_back(s);
  const Args args("run",
                  "Runs a protocol script: lift homing and harness pretension, the 3 s standing calibration,\n"
                  "the protocol's phases, rest and end. Writes a session folder (the last line printed).",
                  specs, {"PROTOCOL.lua"}, with_console_option(argv));
  if (args.print_help_if_requested()) return 0;
  if (!args.has("subject")) throw UsageError("run: --subject SUBJECT.json is required");
  if (args.flag("sim") == args.has("hw")) throw UsageError("run: give exactly one of --sim and --hw DEVICE.json");
  if (args.has("bus") && !args.has("hw")) throw UsageError("run: --bus goes with --hw DEVICE.json");
  ProtocolRun p;
  fill_common(args, p);
  if (args.has("hw")) {
    if (args.has("device") && args.str("device") != args.str("hw"))
      throw UsageError("run: --hw " + args.str("hw") + " names the device config; --device " + args.str("device") +
                       " would be a second one");
    p.device_path = args.str("hw");
    const DeviceConfig device = load_device_config(p.device_path);
    std::string bus = args.has("bus") ? args.str("bus") : device.can.interface;
    if (bus.find(':') == std::string::npos) bus = "socketcan:" + bus;
    try {
      p.hw_bus = can::parse_bus_spec(bus);
    } catch (const Error& e) {
      throw UsageError(std::string("run: ") + (args.has("bus") ? "--bus: " : p.device_path + ": can.interface: ") +
                       e.what());
    }
  }
  p.subject = load_subject_file(args.str("subject"));
  p.out_dir = args.str("out");
  p.max_duration_s = args.number_in("max-duration", 1.0, 7 * 24 * 3600.0);
  p.recalibration_s = 60.0 * args.number_in("recalibrate-every", 0.01, 24 * 60.0);
  p.clinic = args.flag("clinic");
  p.realtime = args.flag("realtime") || p.hw_bus.has_value();  // the real rig runs on the wall clock
  p.console = args.has("console");
  p.console_path = args.str("console");
  if (p.console && !p.realtime)
    std::fprintf(stderr, "bws run: warning: --console without --realtime: the session runs faster than the wall "
                         "clock, and the console's heartbeat is watched in session time (docs/console.md)\n");
  const int rt_priority =
      real_time_priority(args, p.realtime, default_rt_priority(p.hw_bus.has_value()), "--hw or --realtime");
  if (p.clinic) {
    const fs::path root = approval::find_repo_root(p.protocol);
    const approval::ClinicCheck c = approval::check_for_clinic(root, p.protocol, p.model_path, p.device_path);
    if (!c.allowed) {
      std::fprintf(stderr, "bws run: clinic mode refuses %s: %s\n", terminal_safe(p.protocol).c_str(),
                   terminal_safe(c.message).c_str());
      return static_cast<int>(c.status) == 0 ? 2 : static_cast<int>(c.status);
    }
    const auto modules = c.modules;
    p.verifier = [modules](const std::string& name, const std::string&, const std::string& bytes) {
      approval::check_module_bytes(modules, name, bytes);
    };
  }
  p.scheduling = enter_session_scheduling("run", rt_priority, p.realtime);  // before the session's threads start
  if (p.realtime) std::printf("scheduling: %s\n", p.scheduling.c_str());
  supervisor::install_shutdown_handlers();  // SIGINT/SIGTERM: hold, then end the session cleanly
  const ProtocolResult r = run_protocol(p);
  print_phases(r.report);
  if (!r.error.empty())
    std::fprintf(stderr, "bws run: script error: %s (the lift held, the session ended)\n", terminal_safe(r.error).c_str());
  if (r.summary.outcome == "max_duration")
    std::fprintf(stderr, "bws run: the protocol was still running after --max-duration %s s; the session ended\n",
                 args.str("max-duration").c_str());
  std::printf("outcome: %s after %.1f s\n", r.summary.outcome.c_str(), r.summary.duration_s);
  std::printf("%s\n", fs::absolute(r.summary.session_dir).lexically_normal().c_str());
  return r.error.empty() ? 0 : 1;
}

int cmd_check(const std::vector<std::string>& argv) {
  std::vector<OptionSpec> specs = {
      {"subject", "SUBJECT.json", "the subject (default: a virtual hemiplegic subject, Lovett III, right)", ""},
      {"json", "", "print {phases:[{name,start_s,duration_s,cycles}], clipped:[{t_s,command,requested,limit}]}", ""},
      {"max-duration", "S", "simulated time after which a protocol that has not ended fails the check", "14400"},
      {"keep", "DIR", "keep the check's session folder in DIR (default: a temporary folder, removed)", ""},
  };
  for (auto& s : common_options()) specs.push_back(s);
  const Args args("check",
                  "Runs a protocol against the simulator as fast as possible. Exit 0: it ran to the end with\n"
                  "nothing clipped; 1: script error (file:line: message); 2: a request was refused or clipped\n"
                  "by the envelope, or the protocol was still running after --max-duration.",
                  specs, {"PROTOCOL.lua"}, argv);
  if (args.print_help_if_requested()) return 0;
  ProtocolRun p;
  fill_common(args, p);
  p.subject = args.has("subject") ? load_subject_file(args.str("subject")) : default_check_subject();
  p.max_duration_s = args.number_in("max-duration", 1.0, 30 * 24 * 3600.0);
  p.check = true;
  fs::path tmp;
  if (args.has("keep")) {
    p.out_dir = args.str("keep");
  } else {
    p.write_csv = false;  // nobody reads the folder: the log alone is enough for the report
    std::string dir = (fs::temp_directory_path() / "bws-check-XXXXXX").string();
    if (!mkdtemp(dir.data())) throw Error("check: cannot create a temporary folder under " + fs::temp_directory_path().string());
    tmp = dir;
    p.out_dir = dir;
  }
  ProtocolResult r;
  try {
    r = run_protocol(p);
  } catch (...) {
    if (!tmp.empty()) fs::remove_all(tmp);
    throw;
  }
  if (!tmp.empty()) fs::remove_all(tmp);
  const bool cut = r.summary.outcome == "max_duration";
  if (args.flag("json")) {
    nlohmann::json j = r.report;
    j["outcome"] = r.summary.outcome;
    j["duration_s"] = r.summary.duration_s;
    if (r.summary.idle_cut.at_s >= 0.0)
      j["idle_cut"] = {{"at_s", r.summary.idle_cut.at_s}, {"wait_seen_s", r.summary.idle_cut.seen_s},
                       {"wait_ends_s", r.summary.idle_cut.until_s}, {"cycles", r.summary.idle_cut.cycles},
                       {"site", r.summary.idle_cut.site}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    print_phases(r.report);
  }
  if (!r.error.empty()) {
    std::fprintf(stderr, "%s\n", terminal_safe(r.error).c_str());
    return 1;
  }
  const session::IdleCut& idle = r.summary.idle_cut;
  if (cut && idle.at_s >= 0.0) {
    // The verdict simulating to the end would give, without simulating the
    // hours up to it (a 4-hour maximum takes minutes) for a foregone answer.
    const std::string what =
        idle.cycles > 0.0
            ? formatted("bws.wait.cycles at %.1f s needs %.6g more cycles, which cannot all come before %.6g s "
                        "(a leg's hip peaks are at least the segmenter's refractory period apart)",
                        idle.seen_s, idle.cycles, idle.until_s)
            : formatted("bws.wait.seconds at %.1f s waits until %.6g s", idle.seen_s, idle.until_s);
    std::fprintf(stderr,
                 "bws check: %s: %s, past --max-duration %s s: the protocol would still be running at the end "
                 "(simulated to %.1f s, so that its callbacks ran on %.0f s of the wait, and no further)\n",
                 terminal_safe(idle.site.empty() ? p.protocol : idle.site).c_str(), what.c_str(),
                 args.str("max-duration").c_str(), idle.at_s, idle.at_s - idle.seen_s);
    return 2;
  }
  if (cut) {
    std::fprintf(stderr, "bws check: %s was still running after %s s of simulated time\n", p.protocol.c_str(),
                 args.str("max-duration").c_str());
    return 2;
  }
  if (!r.report["clipped"].empty()) {
    std::fprintf(stderr, "bws check: %zu request(s) outside the envelope were clipped\n", r.report["clipped"].size());
    return 2;
  }
  if (!args.flag("json"))
    std::printf("bws check: %s ran to the end in %.1f s of session time, nothing clipped\n", p.protocol.c_str(),
                r.summary.duration_s);
  return 0;
}

}  // namespace bws::app
