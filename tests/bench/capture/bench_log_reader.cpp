// Read speed of the capture LogReader on a real session log (docs/capture.md):
//   bench_log_reader LOG [REPEATS]
// Prints MB/s and events/s for (a) walking the events only and (b) walking
// and decoding every known-channel event into its message type. The first
// pass warms the page cache; the best of REPEATS passes is reported, so the
// figure is the reader's cost, not the disk's. A figure, never an assertion.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "session/capture/log_reader.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Pass {
  double seconds = 0;
  long long events = 0;
  size_t bytes = 0;
  size_t issues = 0;
};

Pass walk(const std::string& path, bool decode) {
  const auto t0 = Clock::now();
  bws::capture::LogReader r(path);
  bws::capture::AllMessages msgs;
  bws::capture::RawEvent ev;
  long long decoded = 0;
  while (r.next(ev)) {
    if (decode && ev.channel_index >= 0) r.visit(ev, msgs, [&](const auto&) { ++decoded; });
  }
  Pass p;
  p.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  p.events = r.events();
  p.bytes = r.size();
  p.issues = r.issues().size();
  if (decode && decoded == 0 && r.events() > 0) std::fprintf(stderr, "warning: no event decoded\n");
  return p;
}

void report(const char* what, const std::string& path, bool decode, int repeats) {
  walk(path, decode);  // page cache warm-up
  Pass best;
  best.seconds = 1e30;
  for (int i = 0; i < repeats; ++i) {
    const Pass p = walk(path, decode);
    if (p.seconds < best.seconds) best = p;
  }
  std::printf("%-18s %8.1f MB in %7.3f s: %8.0f MB/s, %6.2f M events/s (%lld events, %zu issues)\n", what,
              best.bytes / 1e6, best.seconds, best.bytes / 1e6 / best.seconds, best.events / 1e6 / best.seconds,
              best.events, best.issues);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: bench_log_reader LOG [REPEATS]\n");
    return 2;
  }
  const int repeats = argc == 3 ? std::atoi(argv[2]) : 5;
  if (repeats < 1) {
    std::fprintf(stderr, "bench_log_reader: REPEATS must be >= 1, got '%s'\n", argv[2]);
    return 2;
  }
  try {
    report("walk", argv[1], false, repeats);
    report("walk + decode", argv[1], true, repeats);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_log_reader: %s\n", e.what());
    return 1;
  }
  return 0;
}
