// Replay speed with a protocol (issue 6, Measure: "through kinematics,
// estimation, motion and protocol"): the `bws` program itself, as a user runs
// it. Records a protocol session with `bws run --sim`, then replays it with
// `bws replay --script` (the protocol re-run against the recorded streams),
// with and without the csv/ folder. CPU time is the children's user + system
// time (every thread). The baseline in the same run is `bws sessions verify`
// of the recording, which reads every event of the log once. Each replay
// runs five times; the figures end with the medians.
//   bench_replay_protocol BWS PROTOCOL SUBJECT MODEL [WORKDIR]
// With WORKDIR the recording is kept and reused by the next run.
// A figure, never an assertion.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "replay_figures.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using bws::bench::cpu_s;
using bws::bench::report;
using bws::bench::wall_s;

// Runs argv with stdout and stderr to /dev/null; false (and a message) unless it exits 0.
bool run(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  if (rc != 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string line;
    for (const auto& a : args) line += a + " ";
    std::fprintf(stderr, "bench_replay_protocol: failed: %s\n", line.c_str());
    return false;
  }
  return true;
}

std::string only_session(const fs::path& dir) {
  std::string found;
  if (fs::is_directory(dir))
    for (const auto& d : fs::directory_iterator(dir))
      if (fs::exists(d.path() / "events.lcmlog")) found = d.path().string();
  return found;
}

double session_length_s(const std::string& session) {
  std::ifstream in(session + "/manifest.json");
  const nlohmann::json m = nlohmann::json::parse(in, nullptr, false);
  if (m.is_discarded()) return 0.0;
  return 1e-6 * static_cast<double>(m.value("last_utime", int64_t{0}) - m.value("first_utime", int64_t{0}));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: bench_replay_protocol BWS PROTOCOL SUBJECT MODEL [WORKDIR]\n");
    return 2;
  }
  const std::string bws = argv[1], protocol = argv[2], subject = argv[3], model = argv[4];
  const bool keep = argc > 5;
  const fs::path work = keep ? fs::path(argv[5]) : fs::temp_directory_path() / "bws-bench-replay-protocol";
  if (!keep) fs::remove_all(work);
  const fs::path recorded = work / "recorded";

  std::string session = keep ? only_session(recorded) : "";
  double c0 = cpu_s(RUSAGE_CHILDREN), w0 = wall_s();
  if (session.empty()) {
    fs::remove_all(recorded);
    if (!run({bws, "run", protocol, "--sim", "--subject", subject, "--model", model, "--out", recorded.string()}))
      return 1;
    session = only_session(recorded);
    report("recording: bws run --sim", session_length_s(session), cpu_s(RUSAGE_CHILDREN) - c0, wall_s() - w0);
  } else {
    std::printf("reusing the recording in %s\n", session.c_str());
  }
  const double length_s = session_length_s(session);
  std::printf("session: %s (%.0f s, %.0f MB log)\n", session.c_str(), length_s,
              static_cast<double>(fs::file_size(session + "/events.lcmlog")) / 1e6);

  c0 = cpu_s(RUSAGE_CHILDREN);
  w0 = wall_s();
  if (!run({bws, "sessions", "verify", session})) return 1;
  report("baseline: bws sessions verify", length_s, cpu_s(RUSAGE_CHILDREN) - c0, wall_s() - w0);

  // Each variant kRuns times, interleaved, each after sync() (so that every
  // run starts with the previous one's ~600 MB on disk, not in writeback).
  // One run's figure moves by up to 25 % with what the VM's neighbours do;
  // the median of each variant is the figure to quote.
  constexpr int kRuns = 5;
  std::vector<double> cpu[2], wall[2];
  const char* names[2] = {"bws replay --script", "bws replay --script --no-csv"};
  for (int r = 0; r < kRuns; ++r) {
    for (int variant = 0; variant < 2; ++variant) {
      const fs::path out = work / "replayed";
      fs::remove_all(out);
      ::sync();
      std::vector<std::string> args = {bws, "replay", session, "--script", protocol, "--model", model, "--out", out.string()};
      if (variant == 1) args.push_back("--no-csv");
      c0 = cpu_s(RUSAGE_CHILDREN);
      w0 = wall_s();
      if (!run(args)) return 1;
      cpu[variant].push_back(cpu_s(RUSAGE_CHILDREN) - c0);
      wall[variant].push_back(wall_s() - w0);
      report(names[variant], length_s, cpu[variant].back(), wall[variant].back());
      fs::remove_all(out);
    }
  }
  for (int variant = 0; variant < 2; ++variant) {
    const std::string what = std::string("median of ") + std::to_string(kRuns) + ": " + names[variant];
    report(what.c_str(), length_s, bws::bench::median(cpu[variant]), bws::bench::median(wall[variant]));
  }
  if (!keep) fs::remove_all(work);
  return 0;
}
