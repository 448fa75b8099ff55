// The `bws` program: one binary, one subcommand per job. Each subcommand lives
// in its own cmd_*.cpp and declares its options through app/cli.hpp.
// Exit codes: 0 success, 1 runtime failure (bad input file, I/O), 2 usage error.

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "core/version.hpp"

#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>&);
};

const Command kCommands[] = {
    {"simulate", "run a virtual subject through the kinematics pipeline and write a session", bws::app::cmd_simulate},
    {"kinematics", "joint angles and gait cycles from a recorded IMU file (.sto or CSV)", bws::app::cmd_kinematics},
    {"dataset", "build, convert and inspect CoM-estimation datasets", bws::app::cmd_dataset},
    {"train", "train the CoM-height LSTM", bws::app::cmd_train},
    {"eval", "accuracy of a model on a dataset, against the template baseline", bws::app::cmd_eval},
    {"adapt", "correct a model's output offset for one subject from their recorded cycles", bws::app::cmd_adapt},
    {"estimate", "next-cycle CoM height from hip and knee angles (CSV in, CSV out)", bws::app::cmd_estimate},
    {"identify", "harness/lift identification (Ceres) from step and sweep responses, and the gains", bws::app::cmd_identify},
    {"can", "CAN commissioning: decoded CANopen trace, SDO read/write", bws::app::cmd_can},
    {"sim-drive", "the simulated lift, treadmill and load cell as a separate process on the UDP CAN bridge",
     bws::app::cmd_sim_drive},
    {"sim-rig", "a whole simulated rig (lift, treadmill, load cell, walker with five IMUs) on a CAN bus, for `bws run --hw`",
     bws::app::cmd_sim_rig},
    {"run", "run a protocol script as a session (--sim: virtual walker and simulated plant; --hw: the rig on a CAN bus)",
     bws::app::cmd_run},
    {"check", "run a protocol against the simulator as fast as possible: does it end, is anything clipped", bws::app::cmd_check},
    {"protocol", "approve, verify and key protocol files for the clinic (Ed25519)", bws::app::cmd_protocol},
    {"sessions", "list recorded sessions; verify a session's log, manifest, CSV files and input hashes",
     bws::app::cmd_sessions},
    {"export", "CSV per channel or OpenSim .mot joint angles, regenerated from a session's event log",
     bws::app::cmd_export},
    {"replay", "drive the engine from a recorded log, as fast as possible, into a new session", bws::app::cmd_replay},
    {"analyze", "gait analysis per condition; across sessions, strategies compared by one-way ANOVA",
     bws::app::cmd_analyze},
    {"report", "a self-contained HTML report with plots of a session or an analysis", bws::app::cmd_report},
    {"monitor", "a live, read-only view of a session on LCM: safety, lift, force, belt, IMUs, gait, rates",
     bws::app::cmd_monitor},
    {"console", "the interactive Lua console of a session run with --console (local, owner-only socket)",
     bws::app::cmd_console},
};

void print_usage(std::FILE* out) {
  std::fprintf(out, "usage: bws <command> [options]   (bws <command> --help for details)\n\ncommands:\n");
  for (const auto& c : kCommands) std::fprintf(out, "  %-12s %s\n", c.name, c.summary);
  std::fprintf(out, "  %-12s %s\n", "version", "print the software version");
}

// Error messages are one line: the first line of what() only, with any
// control character in it escaped (a message can quote a script's error text
// or a file's cell, which can hold terminal escape sequences).
std::string one_line(const char* what) {
  std::string s(what);
  const auto nl = s.find('\n');
  return bws::terminal_safe(nl == std::string::npos ? s : s.substr(0, nl));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(stdout);
    return 0;
  }
  if (name == "version" || name == "--version") {
    std::printf("bws %s (%s)\n", bws::kVersion, bws::kGitRevision);
    return 0;
  }
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const auto& c : kCommands) {
    if (name != c.name) continue;
    try {
      return c.run(args);
    } catch (const bws::app::UsageError& e) {
      std::fprintf(stderr, "bws %s\n", one_line(e.what()).c_str());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bws %s: %s\n", c.name, one_line(e.what()).c_str());
      return 1;
    }
  }
  std::fprintf(stderr, "bws: unknown command '%s' (bws --help lists them)\n", name.c_str());
  return 2;
}
