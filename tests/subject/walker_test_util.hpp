#pragma once
// Helpers shared by the subject tests: run a walker and collect what the tests measure.

#include "subject/walker.hpp"

#include <cmath>
#include <vector>

namespace bws::subject::testing {

struct Run {
  std::vector<WalkerSample> samples;
  std::vector<GaitEvent> events;
};

inline Run run(const WalkerConfig& cfg, uint64_t seed, double seconds) {
  VirtualWalker w(cfg, seed);
  Run r;
  const int n = static_cast<int>(seconds * cfg.rate_hz);
  r.samples.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const WalkerSample& s = w.step();
    r.samples.push_back(s);
    for (int e = 0; e < s.n_events; ++e) r.events.push_back(s.events[static_cast<size_t>(e)]);
  }
  return r;
}

inline std::vector<double> event_times(const Run& r, GaitEvent::Kind k, Side s) {
  std::vector<double> t;
  for (const GaitEvent& e : r.events)
    if (e.kind == k && e.side == s) t.push_back(e.t_s);
  return t;
}

inline double mean(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m += x;
  return m / static_cast<double>(v.size());
}

inline double sd(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

inline std::vector<double> diffs(const std::vector<double>& t) {
  std::vector<double> d;
  for (size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  return d;
}

}  // namespace bws::subject::testing
