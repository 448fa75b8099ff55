// Crash safety of capture (issue 6, Measure "Crash safety"): kill -9 at seeded
// random moments during real-time simulated lift sessions (`bws simulate
// --realtime --lift constant`, 1 kHz control, every channel). After each kill
// the log must read with LogReader with at most a torn last event and
// manifest.json must parse as one complete JSON document (asserted). How far
// the log's last event is behind the session time at the kill (target
// <= 100 ms) is measured and printed as a figure, not asserted: on a shared
// machine it measures the machine's load as much as capture (the project's
// rule: timing targets are figures, never timed assertions).
//
// Session time at the kill. The session clock is the loop's own: tick i is
// utime i ms, paced on the wall clock from a start the process does not print.
// The test watches each log as it grows (polled every 0.5 ms): whenever it
// sees new bytes at wall time T whose last complete event has utime U, the
// loop had reached U by T, so its start S <= T - U. S_est = the minimum of
// T - U over the observations of the last 200 ms before the kill (if there are
// none, from the last observation on: a log that stopped growing is counted
// from when it stopped), and the session time at the kill is T_kill - S_est.
// This can overstate it (a stall of the control loop inside those 200 ms
// shifts the session clock later and is counted against capture) and
// understates it only by how late the best observation came (publisher pick-up
// <= ~1 ms plus the 0.5 ms poll), which the test prints as the typical
// observation delay. The window is short, not the whole run, because the
// first planned lift move and every missed deadline shift the session clock
// against the wall clock for good (PeriodicSchedule skips missed ticks), and
// that is the loop's lateness (BWS_LOOP), not capture's. 200 ms still holds an
// observation from before any capture stall longer than the 100 ms bound
// (the log grows every 50 ms flush and every 4 KiB).
// No timing is asserted.
//
// Scheduling: the sessions run under SCHED_FIFO (priority 20) and the observer
// (this process) at priority 10, as a clinical real-time session would run;
// on the 2 shared cores of the build machine, with builds at load 6-7, plain
// SCHED_OTHER sessions miss whole 1 ms ticks and the publisher thread waits
// for a core, which measures the machine, not capture (docs/capture.md gives
// both figures). If SCHED_FIFO is not allowed the test says so and goes on
// without it. BWS_CRASH_NO_RT=1 forces the plain run.
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <random>

#include "session/capture/session_probe.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace bws_capture_test;

constexpr uint64_t kSeed = 20261217;    // draws the kill moments; printed
constexpr int kTrials = 50;
constexpr int kParallel = 6;            // the sessions mostly sleep between ticks
constexpr double kDurationS = 6.0;      // session length
constexpr double kKillWindowS = 5.0;    // kill within this long after the first logged bytes
constexpr double kBoundMs = 100.0;      // the capture bound under test
constexpr double kWindowS = 0.2;        // observations used to estimate the session start

double mono_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

uint64_t be(const uint8_t* p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

struct Observation {
  double t_s;      // wall (monotonic) time the bytes were seen
  int64_t utime;   // last complete event in them
};

// Follows a growing log: parses whole events appended since the last look.
class LogFollower {
 public:
  ~LogFollower() {
    if (fd_ >= 0) ::close(fd_);
  }
  // Returns true and the newest complete event's utime if the file grew.
  bool poll(const fs::path& log, int64_t& utime) {
    if (fd_ < 0) {
      fd_ = ::open(log.c_str(), O_RDONLY | O_CLOEXEC);
      if (fd_ < 0) return false;
    }
    const off_t end = ::lseek(fd_, 0, SEEK_END);
    if (end <= static_cast<off_t>(seen_)) return false;
    seen_ = static_cast<size_t>(end);
    buf_.resize(seen_ - base_);
    const ssize_t n = ::pread(fd_, buf_.data(), buf_.size(), static_cast<off_t>(base_));
    if (n <= 0) return false;
    bool any = false;
    size_t p = 0;
    while (p + 28 <= static_cast<size_t>(n)) {
      if (be(&buf_[p], 4) != 0xEDA1DA01u) return false;  // not a bws log any more: the final check reports it
      const auto ts = static_cast<int64_t>(be(&buf_[p + 12], 8));
      const size_t len = 28 + be(&buf_[p + 20], 4) + be(&buf_[p + 24], 4);
      if (p + len > static_cast<size_t>(n)) break;
      last_ = ts;
      any = true;
      p += len;
    }
    base_ += p;
    if (any) utime = last_;
    return any;
  }

 private:
  int fd_ = -1;
  size_t base_ = 0;  // offset of the first event not yet parsed
  size_t seen_ = 0;
  int64_t last_ = -1;
  std::vector<uint8_t> buf_;
};

struct Trial {
  int index = 0;
  double kill_delay_s = 0;
  fs::path out;
  pid_t pid = -1;
  fs::path session, log;
  LogFollower follower;
  std::vector<Observation> obs;
  double kill_at_s = -1, killed_s = -1;
  bool exited_early = false;
};

TEST(CrashSafety, KillNineLeavesAReadableLogAndAWholeManifest) {
  bws::test::TempDir tmp;
  int fifo = 0;  // the sessions' SCHED_FIFO priority, 0 = plain scheduling
  const char* no_rt = std::getenv("BWS_CRASH_NO_RT");
  if (no_rt == nullptr || std::string(no_rt) != "1") {
    sched_param sp{};
    sp.sched_priority = 10;
    if (::sched_setscheduler(0, SCHED_FIFO, &sp) == 0) fifo = 20;
    else std::printf("note: SCHED_FIFO not allowed (%s); the trials run with plain scheduling\n", std::strerror(errno));
  }
  struct RestoreScheduling {
    ~RestoreScheduling() {
      sched_param sp{};
      ::sched_setscheduler(0, SCHED_OTHER, &sp);
    }
  } restore;
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> delay(0.0, kKillWindowS);
  std::vector<std::unique_ptr<Trial>> trials;
  for (int i = 0; i < kTrials; ++i) {
    auto t = std::make_unique<Trial>();
    t->index = i;
    t->kill_delay_s = delay(rng);
    t->out = tmp.path() / ("trial" + std::to_string(i));
    fs::create_directories(t->out);
    trials.push_back(std::move(t));
  }

  size_t next = 0;
  std::vector<Trial*> running;
  while (next < trials.size() || !running.empty()) {
    while (running.size() < kParallel && next < trials.size()) {
      Trial& t = *trials[next++];
      t.pid = spawn({BWS_BINARY, "simulate", "--realtime", "--lift", "constant", "--duration",
                     std::to_string(kDurationS), "--seed", std::to_string(t.index + 1), "--out", t.out.string()},
                    t.out / "stdout", t.out / "stderr", fifo);
      ASSERT_GT(t.pid, 0);
      running.push_back(&t);
    }
    const timespec nap{0, 500000};
    ::nanosleep(&nap, nullptr);
    for (auto it = running.begin(); it != running.end();) {
      Trial& t = **it;
      const double now = mono_s();
      if (t.log.empty()) {
        t.session = session_folder(t.out);
        if (!t.session.empty() && fs::exists(t.session / "events.lcmlog")) t.log = t.session / "events.lcmlog";
      }
      int64_t u = 0;
      if (!t.log.empty() && t.follower.poll(t.log, u)) {
        t.obs.push_back({now, u});
        if (t.kill_at_s < 0) t.kill_at_s = now + t.kill_delay_s;
      }
      int status = 0;
      if (t.killed_s < 0 && t.kill_at_s > 0 && mono_s() >= t.kill_at_s) {
        t.killed_s = mono_s();
        ::kill(t.pid, SIGKILL);
      }
      if (::waitpid(t.pid, &status, t.killed_s < 0 ? WNOHANG : 0) == t.pid) {
        t.exited_early = t.killed_s < 0 || !WIFSIGNALED(status);
        it = running.erase(it);
      } else {
        ++it;
      }
    }
  }

  std::vector<double> lags, delays;
  int torn = 0, over_bound = 0;
  double worst = -1e9;
  int worst_trial = -1;
  for (const auto& tp : trials) {
    const Trial& t = *tp;
    SCOPED_TRACE("trial " + std::to_string(t.index) + " (seed " + std::to_string(t.index + 1) + ", kill " +
                 std::to_string(t.kill_delay_s) + " s after the first logged bytes), " + t.out.string());
    ASSERT_FALSE(t.exited_early) << "bws ended before the kill: " << slurp(t.out / "stderr");
    ASSERT_FALSE(t.obs.empty());
    // The manifest: one complete JSON document, never a torn one.
    nlohmann::json m;
    ASSERT_NO_THROW(m = read_manifest(t.session / "manifest.json"));
    EXPECT_EQ(m.value("format", ""), "bws-session/1");
    EXPECT_EQ(m.value("outcome", ""), "running");
    // The log: everything readable, at most a torn last event.
    const LogCheck c = check_log(t.log);
    EXPECT_TRUE(c.other_issues.empty()) << c.other_issues.front();
    EXPECT_LE(c.truncated, 1);
    torn += c.truncated;
    ASSERT_GT(c.events, 0);
    // Session time at the kill, from the observations of its last second.
    const double from = std::min(t.killed_s - kWindowS, t.obs.back().t_s);
    double start = 1e300;
    std::vector<double> offsets;
    for (const Observation& o : t.obs) {
      if (o.t_s < from) continue;
      const double s = o.t_s - 1e-6 * static_cast<double>(o.utime);
      start = std::min(start, s);
      offsets.push_back(s);
    }
    std::sort(offsets.begin(), offsets.end());
    delays.push_back(1e3 * (offsets[offsets.size() / 2] - start));
    const double session_ms = 1e3 * (t.killed_s - start);
    const double lag_ms = session_ms - 1e-3 * static_cast<double>(c.last_utime);
    if (lag_ms > kBoundMs) ++over_bound;
    lags.push_back(lag_ms);
    if (lag_ms > worst) {
      worst = lag_ms;
      worst_trial = t.index;
    }
  }
  std::sort(lags.begin(), lags.end());
  std::sort(delays.begin(), delays.end());
  std::printf("[ figure ] crash safety: %d kill -9 trials (seed %llu, %d at a time, %.0f s real-time lift sessions, %s): "
              "log behind the session clock at the kill: worst %.1f ms (trial %d), median %.1f ms, best %.1f ms; "
              "%d torn last events, 0 other issues; every manifest whole; target <= %.0f ms %s (%d trials over)\n",
              kTrials, static_cast<unsigned long long>(kSeed), kParallel, kDurationS,
              fifo > 0 ? "SCHED_FIFO" : "plain scheduling", worst, worst_trial,
              lags[lags.size() / 2], lags.front(), torn, kBoundMs, over_bound == 0 ? "met" : "MISSED", over_bound);
  if (!delays.empty())
    std::printf("[ figure ] crash safety: session-start estimate: median observation delay over the best one "
                "%.2f ms (worst trial %.2f ms)\n",
                delays[delays.size() / 2], delays.back());
}

}  // namespace
