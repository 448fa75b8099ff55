// CPU cost of capture at full rate (issue 6, Measure "Capture overhead"):
//   bench_capture_overhead LOG [SECONDS] [OUT_DIR]
// LOG is a session log of a 1 kHz-control lift session with every channel
// (`bws simulate --lift constant --duration 60 --seed 1`, see docs/capture.md).
// Its events are pushed, paced in real time on 1 ms absolute deadlines, into
// the same MessageRing the control loop uses, and the real capture path takes
// them off: the Publisher thread (decode, SessionWriter: encode, log event,
// CSV row, write, flush every 50 ms) and the writer's fsync thread, with the
// options `bws simulate` uses.
//
// Measured: CPU time of the process minus that of the feeding thread
// (CLOCK_PROCESS_CPUTIME_ID - CLOCK_THREAD_CPUTIME_ID of the feeder): exactly
// the publisher and fsync threads. Per second of session, as % of one core.
// Baseline, same run: the same threads over an empty ring for as long (the
// publisher's 1 ms polling). Also shown: capture without fsync, and the
// feeder's own ring pushes (what the control thread pays per message).
// A figure, never an assertion; the target is <= 5 % of one core.
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "session/capture/log_reader.hpp"
#include "session/capture/session_writer.hpp"
#include "session/control/message_ring.hpp"
#include "session/control/publisher.hpp"

namespace {

namespace fs = std::filesystem;
using bws::capture::AllMessages;
using bws::capture::LogReader;
using bws::capture::RawEvent;

double cpu_s(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void sleep_until_ns(int64_t t) {
  timespec ts{static_cast<time_t>(t / 1000000000LL), static_cast<long>(t % 1000000000LL)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

struct Result {
  double session_s = 0;
  double capture_cpu_s = 0;  // publisher + fsync threads
  double feeder_cpu_s = 0;   // ring pushes (+ decoding the source log, which the control loop does not do)
  int64_t events = 0;
  int64_t dropped = 0;
};

// feed = false: the baseline, nothing pushed for the same wall time.
Result run(const std::string& log_path, double seconds, const fs::path& out, bool feed, bool fsync) {
  bws::capture::SessionOptions o;  // the defaults `bws simulate` uses
  o.out_dir = out.string();
  o.kind = "bench";
  o.seed = feed ? (fsync ? 1 : 2) : 3;
  o.start_utc = 0;
  o.new_name_if_taken = true;
  o.fsync_on_flush = fsync;
  Result r;
  {
    bws::capture::SessionWriter writer(o);
    bws::control::MessageRing ring(8192, 4096, bws::control::MessageRing::WhenFull::Drop);
    bws::control::Publisher publisher(ring, writer);
    LogReader log(log_path);
    AllMessages msgs;
    RawEvent ev;
    bool have = log.next(ev);
    const int64_t first = have ? ev.timestamp : 0;
    const int64_t end_us = static_cast<int64_t>(seconds * 1e6);
    const double proc0 = cpu_s(CLOCK_PROCESS_CPUTIME_ID), feed0 = cpu_s(CLOCK_THREAD_CPUTIME_ID);
    publisher.start();
    const int64_t t0 = mono_ns();
    for (int64_t tick_us = 0; tick_us <= end_us; tick_us += 1000) {
      sleep_until_ns(t0 + tick_us * 1000);
      while (feed && have && ev.timestamp - first <= tick_us) {
        log.visit(ev, msgs, [&](const auto& m) { ring.push(m, ev.timestamp - first); });
        have = log.next(ev);
      }
    }
    const double feed1 = cpu_s(CLOCK_THREAD_CPUTIME_ID);
    publisher.stop();
    writer.flush();  // the last fsync belongs to the session
    const double proc1 = cpu_s(CLOCK_PROCESS_CPUTIME_ID);
    r.session_s = seconds;
    r.feeder_cpu_s = feed1 - feed0;
    r.capture_cpu_s = (proc1 - proc0) - r.feeder_cpu_s;  // stop()'s drain and the last fsync count as capture
    r.events = writer.event_count();
    r.dropped = static_cast<int64_t>(ring.dropped());
    if (publisher.failed()) {
      std::fprintf(stderr, "bench_capture_overhead: capture failed: %s\n", publisher.error().c_str());
      std::exit(1);
    }
    writer.finish("completed", 0);
  }
  return r;
}

double pct(double cpu, double session_s) { return 100.0 * cpu / session_s; }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr, "usage: bench_capture_overhead LOG [SECONDS=20] [OUT_DIR]\n");
    return 2;
  }
  const std::string log = argv[1];
  const double seconds = argc > 2 ? std::atof(argv[2]) : 20.0;
  if (!(seconds > 0)) {
    std::fprintf(stderr, "bench_capture_overhead: SECONDS must be > 0, got '%s'\n", argv[2]);
    return 2;
  }
  const fs::path out = argc > 3 ? fs::path(argv[3]) : fs::temp_directory_path() / "bws-bench-capture";
  try {
    {
      LogReader probe(log);
      RawEvent ev;
      int64_t first = -1, last = -1;
      while (probe.next(ev)) {
        if (first < 0) first = ev.timestamp;
        last = ev.timestamp;
      }
      if (last - first < static_cast<int64_t>(seconds * 1e6))
        std::fprintf(stderr, "bench_capture_overhead: warning: %s holds %.1f s, less than %.1f s; the rest is idle\n",
                     log.c_str(), 1e-6 * static_cast<double>(last - first), seconds);
    }
    fs::remove_all(out);
    const Result base = run(log, seconds, out, false, true);
    const Result cap = run(log, seconds, out, true, true);
    const Result nosync = run(log, seconds, out, true, false);
    uintmax_t bytes = 0;
    for (const auto& e : fs::recursive_directory_iterator(out))
      if (e.is_regular_file() && e.path().string().find("seed1") != std::string::npos) bytes += e.file_size();
    fs::remove_all(out);
    std::printf("capture overhead, %.0f s of session paced in real time from %s\n", seconds, log.c_str());
    std::printf("  %lld events (%.0f/s), %.0f kB/s written (log + CSV), ring drops %lld\n",
                static_cast<long long>(cap.events), static_cast<double>(cap.events) / seconds,
                static_cast<double>(bytes) / 1e3 / seconds, static_cast<long long>(cap.dropped));
    std::printf("  baseline (publisher polling an empty ring):  %.3f %% of one core\n",
                pct(base.capture_cpu_s, base.session_s));
    std::printf("  capture, fsync every 50 ms (bws default):    %.3f %% of one core (%.3f %% over the baseline)\n",
                pct(cap.capture_cpu_s, cap.session_s), pct(cap.capture_cpu_s - base.capture_cpu_s, cap.session_s));
    std::printf("  capture without fsync:                       %.3f %% of one core\n",
                pct(nosync.capture_cpu_s, nosync.session_s));
    std::printf("  feeder (ring pushes + decoding the source):  %.3f %% of one core\n",
                pct(cap.feeder_cpu_s, cap.session_s));
    std::printf("[ figure ] capture overhead: %.2f %% of one core at full rate (target <= 5 %%)\n",
                pct(cap.capture_cpu_s, cap.session_s));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_capture_overhead: %s\n", e.what());
    return 1;
  }
  return 0;
}
