#pragma once
// What the replay benchmarks measure and how they print it: CPU time from
// getrusage (RUSAGE_SELF: this process, every thread; RUSAGE_CHILDREN: the
// programs it ran), wall time, and one "[ figure ]" line per variant.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

namespace bws::bench {

inline double cpu_s(int who) {
  rusage u{};
  getrusage(who, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

inline double wall_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The middle value (the mean of the middle two for an even count).
inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

inline void report(const char* what, double session_s, double cpu, double wall) {
  std::printf("[ figure ] %-40s %7.1f s session: CPU %6.2f s (%6.0fx real time), wall %6.2f s (%6.0fx)\n", what,
              session_s, cpu, session_s / cpu, wall, session_s / wall);
}

}  // namespace bws::bench
