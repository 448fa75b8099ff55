// The 1 kHz loop benchmark (issue "motion"): the whole session loop -- the
// virtual walker and IMUs, kinematics, the LSTM estimation hop on its worker,
// the lift loop (supervisor, controller, envelope) and the simulated plant --
// paced on the wall clock for S seconds, against a bare clock_nanosleep loop
// measured in the same run, each without and with a CPU-loading process
// beside it (one busy child per core). Lateness = wake-up time minus the
// absolute deadline, into the LatenessHistogram the engine uses
// (session/control/lateness.hpp). Overruns: ticks whose deadline had already
// passed when the loop went to sleep (skipped, never burst).
// Target: engine p99 <= bare-loop p99 + 50 us.
//
// The plant is behind the in-process CAN bus by default (hardware/simcan
// CanRig: the real CANopen master drivers, RPDO/TPDO/SYNC frames every tick),
// or straight on the plant with --sim-rig. A benchmark program, not a test:
// it prints figures.
//
//   bench_loop [--seconds S] [--fifo] [--sim-rig]
//     --seconds S  length of each of the four measurements (default 60)
//     --fifo       run the loops SCHED_FIFO (priority 80) with memory locked;
//                  the loading children stay SCHED_OTHER
//     --sim-rig    the devices straight on the plant instead of over CAN
#include "core/clock.hpp"
#include "core/error.hpp"
#include "core/thread_role.hpp"
#include "hardware/sim/sim_rig.hpp"
#include "hardware/simcan/can_rig.hpp"
#include "session/control/lateness.hpp"
#include "session/simulation/simulate.hpp"
#include "support/temp_dir.hpp"

#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <tuple>
#include <vector>

namespace {

using bws::control::LatenessHistogram;

constexpr int64_t kPeriodNs = 1000000;  // 1 kHz
constexpr int kFifoPriority = 80;
constexpr double kTargetMarginUs = 50.0;

int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

struct LoopResult {
  LatenessHistogram lateness;
  uint64_t overruns = 0;
  int64_t ring_dropped = 0;  // engine only
};

// The baseline: nothing but absolute-deadline sleeps, skipping missed deadlines
// the way PeriodicSchedule does.
void bare_loop(double seconds, LoopResult& r) {
  const int64_t n = static_cast<int64_t>(seconds * 1e9 / kPeriodNs);
  int64_t next = monotonic_ns();
  for (int64_t i = 0; i < n; ++i) {
    next += kPeriodNs;
    const int64_t now = monotonic_ns();
    if (now > next) {
      ++r.overruns;
      next += ((now - next) / kPeriodNs + 1) * kPeriodNs;
    }
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(next / 1000000000LL);
    ts.tv_nsec = static_cast<long>(next % 1000000000LL);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    r.lateness.add(monotonic_ns() - next);
  }
}

// The steady clock, recording how late each absolute-deadline sleep wakes.
class LatenessClock final : public bws::Clock {
 public:
  explicit LatenessClock(LatenessHistogram& h) : h_(h) {}
  int64_t now_ns() const override { return steady_.now_ns(); }
  void sleep_until(int64_t t_ns) override {
    steady_.sleep_until(t_ns);
    h_.add(steady_.now_ns() - t_ns);
  }

 private:
  bws::SteadyClock steady_;
  LatenessHistogram& h_;
};

void engine_loop(double seconds, bool can_bus, LoopResult& r) {
  bws::test::TempDir tmp("bws-bench-loop");
  bws::session::SimulateOptions o;
  o.duration_s = seconds;
  o.realtime = true;
  o.out_dir = tmp.path().string();
  o.model_path = BWS_DEFAULT_MODEL;
  bws::session::LiftSessionOptions lift;
  lift.strategy = bws::session::Strategy::Vcha;
  lift.make_plant = can_bus ? bws::session::PlantFactory(bws::simcan::make_can_rig)
                            : bws::session::PlantFactory(bws::sim::make_sim_rig);
  o.lift = lift;
  LatenessClock clock(r.lateness);
  const bws::session::SimulateSummary s = bws::session::run_simulation(o, clock, std::time(nullptr));
  r.overruns = s.overruns;
  r.ring_dropped = s.ring_dropped;
}

// One spinning child per core, SCHED_OTHER, killed (by pid) when the phase ends.
class CpuLoad {
 public:
  explicit CpuLoad(int children) {
    for (int i = 0; i < children; ++i) {
      const pid_t pid = fork();
      if (pid < 0) throw bws::Error(std::string("bench_loop: fork failed: ") + std::strerror(errno));
      if (pid == 0) spin();
      pids_.push_back(pid);
    }
  }
  ~CpuLoad() {
    for (const pid_t pid : pids_) kill(pid, SIGKILL);
    for (const pid_t pid : pids_) waitpid(pid, nullptr, 0);
  }
  CpuLoad(const CpuLoad&) = delete;
  CpuLoad& operator=(const CpuLoad&) = delete;

 private:
  [[noreturn]] static void spin() {
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the benchmark
    const sched_param normal{};
    sched_setscheduler(0, SCHED_OTHER, &normal);
    volatile uint64_t x = 0;
    for (;;) x = x + 1;
  }
  std::vector<pid_t> pids_;
};

// The engine's own way in (core/thread_role.hpp), as `bws run --hw` takes it.
bool enter_fifo() {
  const bws::RealTimeOutcome rt = bws::enter_real_time(kFifoPriority);
  std::fprintf(stderr, "bench_loop: %s\n", rt.description.c_str());
  return rt.fifo;
}

void print_row(const char* loop, const char* load, const LoopResult& r) {
  const LatenessHistogram& h = r.lateness;
  std::printf("%-7s %-5s %8lld %8.0f %8.0f %8.0f %9.0f %9llu", loop, load, static_cast<long long>(h.count()),
              h.quantile_us(0.5), h.quantile_us(0.99), h.quantile_us(0.999), h.max_us(),
              static_cast<unsigned long long>(r.overruns));
  if (r.ring_dropped > 0) std::printf("   (ring dropped %lld)", static_cast<long long>(r.ring_dropped));
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 60.0;
  bool fifo = false;
  bool can_bus = true;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) {
      char* end = nullptr;
      seconds = std::strtod(argv[++i], &end);
      if (*end != '\0' || !(seconds >= 4.0)) {
        std::fprintf(stderr, "bench_loop: --seconds '%s' must be a number of at least 4 (the walker stands 3 s)\n",
                     argv[i]);
        return 2;
      }
    } else if (std::strcmp(argv[i], "--fifo") == 0) {
      fifo = true;
    } else if (std::strcmp(argv[i], "--sim-rig") == 0) {
      can_bus = false;
    } else {
      std::fprintf(stderr, "usage: bench_loop [--seconds S] [--fifo] [--sim-rig]\n");
      return 2;
    }
  }
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  const bool fifo_on = fifo && enter_fifo();
  std::printf("1 kHz loop, %g s per measurement, %s, %ld cores; engine: walker + IMUs + kinematics + LSTM (%s) + "
              "lift loop + %s, VCHA\n",
              seconds, fifo_on ? "SCHED_FIFO 80, mlockall" : "SCHED_OTHER", cores, BWS_DEFAULT_MODEL,
              can_bus ? "CANopen drivers over the in-process CAN bus (CanRig)" : "devices straight on the plant (SimRig)");
  std::fflush(stdout);

  try {
    LoopResult bare_idle, engine_idle, bare_loaded, engine_loaded;
    bare_loop(seconds, bare_idle);
    engine_loop(seconds, can_bus, engine_idle);
    {
      CpuLoad load(static_cast<int>(cores));
      bare_loop(seconds, bare_loaded);
      engine_loop(seconds, can_bus, engine_loaded);
    }
    std::printf("\nlateness [us]   %8s %8s %8s %8s %9s %9s\n", "ticks", "p50", "p99", "p99.9", "max", "overruns");
    print_row("bare", "idle", bare_idle);
    print_row("engine", "idle", engine_idle);
    print_row("bare", "load", bare_loaded);
    print_row("engine", "load", engine_loaded);
    std::printf("\ntarget engine p99 <= bare p99 + %.0f us:\n", kTargetMarginUs);
    for (const auto& [name, bare, engine] :
         {std::tuple<const char*, const LoopResult*, const LoopResult*>{"idle", &bare_idle, &engine_idle},
          {"load", &bare_loaded, &engine_loaded}}) {
      const double b = bare->lateness.quantile_us(0.99), e = engine->lateness.quantile_us(0.99);
      std::printf("  %-5s engine p99 %.0f us vs bare p99 %.0f + %.0f us: %s\n", name, e, b, kTargetMarginUs,
                  e <= b + kTargetMarginUs ? "met" : "NOT met");
    }
  } catch (const bws::Error& e) {
    std::fprintf(stderr, "bench_loop: %s\n", e.what());
    return 1;
  }
  return 0;
}
