// Replay speed (issue 6, Measure): a long session replayed through kinematics,
// estimation, the lift loop and the recorded requests, as CPU time per second
// of session (target: a 30-minute session >= 500x real time on one core).
//   bench_replay MODEL [MINUTES] [WORKDIR]
// Records a VCHA session of MINUTES (default 30) with the virtual walker and
// the simulated plant, then replays it (a) on the recorded plant and (b) with
// --resimulate. CPU time is the process's user + system time over the replay
// (every thread: session loop, publisher, estimator worker). The baseline,
// measured in the same run, is one LogReader pass decoding every event of the
// same log: the floor any replay has to pay. A figure, never an assertion.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "hardware/sim/sim_rig.hpp"
#include "session/capture/log_reader.hpp"
#include "session/replay/replay.hpp"
#include "session/simulation/simulate.hpp"

namespace {

namespace fs = std::filesystem;

double cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double wall_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void report(const char* what, double session_s, double cpu, double wall) {
  std::printf("[ figure ] %-34s %7.1f s session: CPU %6.2f s (%6.0fx real time), wall %6.2f s (%6.0fx)\n", what,
              session_s, cpu, session_s / cpu, wall, session_s / wall);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_replay MODEL [MINUTES] [WORKDIR]\n");
    return 2;
  }
  const std::string model = argv[1];
  const double minutes = argc > 2 ? std::atof(argv[2]) : 30.0;
  const fs::path work = argc > 3 ? fs::path(argv[3]) : fs::temp_directory_path() / "bws-bench-replay";
  fs::remove_all(work);

  bws::session::SimulateOptions o;
  o.walker.profile = bws::subject::Profile::Hemiplegic;
  o.walker.paretic_side = bws::Side::Right;
  o.duration_s = 60.0 * minutes;
  o.seed = 3;
  o.out_dir = (work / "recorded").string();
  o.model_path = model;
  bws::session::LiftSessionOptions lift;
  lift.strategy = bws::session::Strategy::Vcha;
  lift.support_ratio = 0.4;
  lift.make_plant = bws::sim::make_sim_rig;
  o.lift = lift;
  bws::SimClock clock;
  double c0 = cpu_s(), w0 = wall_s();
  const std::string session = bws::session::run_simulation(o, clock, 1700000000).session_dir;
  const double session_s = o.duration_s;
  report("recording (walker + plant)", session_s, cpu_s() - c0, wall_s() - w0);
  const std::string log = session + "/events.lcmlog";
  std::printf("log: %s (%.0f MB)\n", log.c_str(), static_cast<double>(fs::file_size(log)) / 1e6);

  c0 = cpu_s();
  w0 = wall_s();
  {
    bws::capture::LogReader reader(log);
    bws::capture::AllMessages msgs;
    bws::capture::RawEvent ev;
    long long n = 0;
    while (reader.next(ev)) n += reader.visit(ev, msgs, [](const auto&) {}) ? 1 : 0;
    std::printf("baseline: %lld events decoded\n", n);
  }
  report("baseline: read + decode the log", session_s, cpu_s() - c0, wall_s() - w0);

  for (const bool resimulate : {false, true}) {
    bws::replay::ReplayRequest r;
    r.log_path = log;
    r.manifest = bws::replay::manifest_next_to(log, &r.manifest_path);
    r.model_path = model;
    r.resimulate = resimulate;
    r.sim_plant = bws::sim::make_sim_rig;
    r.out_dir = (work / (resimulate ? "resimulated" : "replayed")).string();
    c0 = cpu_s();
    w0 = wall_s();
    const bws::replay::ReplayResult res = bws::replay::run_replay(r);
    report(resimulate ? "replay --resimulate" : "replay (recorded plant)", res.summary.duration_s, cpu_s() - c0,
           wall_s() - w0);
  }
  fs::remove_all(work);
  return 0;
}
