// Replay speed (issue 6, Measure): a long session replayed through kinematics,
// estimation, the lift loop and the recorded requests, as CPU time per second
// of session (target: a 30-minute session >= 500x real time on one core).
//   bench_replay MODEL [MINUTES] [WORKDIR]
// Records a VCHA session of MINUTES (default 30) with the virtual walker and
// the simulated plant, then replays it on the recorded plant (with and
// without the csv/ folder) and with --resimulate. CPU time is the process's
// user + system time over the replay (every thread: session loop, publisher,
// estimator worker). The baseline,
// measured in the same run, is one LogReader pass decoding every event of the
// same log: the floor any replay has to pay. A figure, never an assertion.
// With an explicit WORKDIR the recording is kept there and reused by the next
// run with the same MINUTES (profiling the replay without re-recording).

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "hardware/sim/sim_rig.hpp"
#include "session/capture/log_reader.hpp"
#include "session/replay/replay.hpp"
#include "session/simulation/simulate.hpp"
#include "replay_figures.hpp"

namespace {

namespace fs = std::filesystem;
using bws::bench::cpu_s;
using bws::bench::report;
using bws::bench::wall_s;

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_replay MODEL [MINUTES] [WORKDIR]\n");
    return 2;
  }
  const std::string model = argv[1];
  const double minutes = argc > 2 ? std::atof(argv[2]) : 30.0;
  const bool keep = argc > 3;
  const fs::path work = keep ? fs::path(argv[3]) : fs::temp_directory_path() / "bws-bench-replay";
  if (!keep) fs::remove_all(work);
  char recorded_name[64];
  std::snprintf(recorded_name, sizeof recorded_name, "recorded-%gmin", minutes);
  const fs::path recorded = work / recorded_name;

  bws::session::SimulateOptions o;
  o.walker.profile = bws::subject::Profile::Hemiplegic;
  o.walker.paretic_side = bws::Side::Right;
  o.duration_s = 60.0 * minutes;
  o.seed = 3;
  o.out_dir = recorded.string();
  o.model_path = model;
  bws::session::LiftSessionOptions lift;
  lift.strategy = bws::session::Strategy::Vcha;
  lift.support_ratio = 0.4;
  lift.make_plant = bws::sim::make_sim_rig;
  o.lift = lift;
  const double session_s = o.duration_s;
  std::string session;
  if (keep && fs::is_directory(recorded))
    for (const auto& d : fs::directory_iterator(recorded))
      if (fs::exists(d.path() / "events.lcmlog")) session = d.path().string();
  double c0 = cpu_s(RUSAGE_SELF), w0 = wall_s();
  if (session.empty()) {
    fs::remove_all(recorded);
    bws::SimClock clock;
    session = bws::session::run_simulation(o, clock, 1700000000).session_dir;
    report("recording (walker + plant)", session_s, cpu_s(RUSAGE_SELF) - c0, wall_s() - w0);
  } else {
    std::printf("reusing the recording in %s\n", session.c_str());
  }
  const std::string log = session + "/events.lcmlog";
  std::printf("log: %s (%.0f MB)\n", log.c_str(), static_cast<double>(fs::file_size(log)) / 1e6);

  c0 = cpu_s(RUSAGE_SELF);
  w0 = wall_s();
  {
    bws::capture::LogReader reader(log);
    bws::capture::AllMessages msgs;
    bws::capture::RawEvent ev;
    long long n = 0;
    while (reader.next(ev)) n += reader.visit(ev, msgs, [](const auto&) {}) ? 1 : 0;
    std::printf("baseline: %lld events decoded\n", n);
  }
  report("baseline: read + decode the log", session_s, cpu_s(RUSAGE_SELF) - c0, wall_s() - w0);

  struct Variant {
    const char* name;
    bool resimulate, csv;
  };
  for (const Variant& v : {Variant{"replay (recorded plant)", false, true},
                           Variant{"replay --no-csv (recorded plant)", false, false},
                           Variant{"replay --resimulate", true, true}}) {
    bws::replay::ReplayRequest r;
    r.log_path = log;
    r.manifest = bws::replay::manifest_next_to(log, &r.manifest_path);
    r.model_path = model;
    r.resimulate = v.resimulate;
    r.write_csv = v.csv;
    r.sim_plant = bws::sim::make_sim_rig;
    r.out_dir = (work / "replayed").string();
    fs::remove_all(r.out_dir);
    c0 = cpu_s(RUSAGE_SELF);
    w0 = wall_s();
    const bws::replay::ReplayResult res = bws::replay::run_replay(r);
    report(v.name, res.summary.duration_s, cpu_s(RUSAGE_SELF) - c0, wall_s() - w0);
    fs::remove_all(r.out_dir);
  }
  if (!keep) fs::remove_all(work);
  return 0;
}
