#include "report/lift_trace.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "session/capture/log_reader.hpp"

namespace bws::report {
namespace {

// Grid decimation state of one series in one window.
struct Decimator {
  double next_s = -INFINITY;
  void add(double t, double v, double period, std::vector<double>& ts, std::vector<double>& vs) {
    if (t + 1e-9 < next_s) return;  // 1 ns: the grid must not miss a sample by rounding
    ts.push_back(t);
    vs.push_back(v);
    // From the sample's own time: a gap in the recording does not make the
    // next samples bunch up to "catch up" with the grid.
    next_s = t + period;
  }
};

struct Predicted {
  double start_s = 0.0;
  std::vector<double> t_s, height_m;  // the 100 points
};

}  // namespace

std::vector<TraceWindow> representative_windows(const analysis::SessionAnalysis& analysis, double length_s) {
  std::vector<TraceWindow> out;
  for (const auto& c : analysis.conditions) {
    if (c.strategy != "vcha" && c.strategy != "blend") continue;
    if (!(c.end_s > c.start_s)) continue;
    const double mid = 0.5 * (c.start_s + c.end_s);
    const double half = 0.5 * std::min(length_s, c.end_s - c.start_s);
    out.push_back({c.name, mid - half, mid + half});
  }
  return out;
}

LiftTraces read_lift_traces(const std::string& log_path, const std::vector<TraceWindow>& windows, double rate_hz) {
  LiftTraces out;
  out.traces.resize(windows.size());
  for (size_t w = 0; w < windows.size(); ++w) {
    out.traces[w].condition = windows[w].condition;
    out.traces[w].start_s = windows[w].start_s;
    out.traces[w].end_s = windows[w].end_s;
  }
  if (windows.empty()) return out;
  const double period = 1.0 / rate_hz;
  capture::LogReader reader(log_path);
  capture::RawEvent ev;
  lift_state_t state;
  lift_command_t cmd;
  com_prediction_t pred;
  gait_cycle_t cycle;
  std::vector<Decimator> dec_state(windows.size()), dec_cmd(windows.size());
  std::vector<std::vector<Predicted>> predicted(windows.size());
  std::map<std::pair<int, int>, double> cycle_end_s;  // (side, index) -> end_s
  const auto window_of = [&](double t) -> int {
    for (size_t w = 0; w < windows.size(); ++w)
      if (t >= windows[w].start_s - 1e-6 && t <= windows[w].end_s + 1e-6) return static_cast<int>(w);  // 1 us: utime resolution
    return -1;
  };
  while (reader.next(ev)) {
    if (ev.channel_index == channel_of<lift_state_t>::index || ev.channel_index == channel_of<lift_command_t>::index) {
      // The log timestamp is the session utime: skip decoding outside the windows.
      const int w = window_of(static_cast<double>(ev.timestamp) * 1e-6);
      if (w < 0) continue;
      auto& tr = out.traces[static_cast<size_t>(w)];
      if (ev.channel_index == channel_of<lift_state_t>::index) {
        if (!reader.decode(ev, state)) continue;
        const double t = static_cast<double>(state.utime) * 1e-6;
        if (window_of(t) == w) dec_state[static_cast<size_t>(w)].add(t, state.position_m, period, tr.measured_t_s, tr.measured_m);
      } else {
        if (!reader.decode(ev, cmd)) continue;
        const double t = static_cast<double>(cmd.utime) * 1e-6;
        if (window_of(t) == w) dec_cmd[static_cast<size_t>(w)].add(t, cmd.position_m, period, tr.commanded_t_s, tr.commanded_m);
      }
    } else if (ev.channel_index == channel_of<gait_cycle_t>::index) {
      if (reader.decode(ev, cycle)) cycle_end_s[{cycle.side, cycle.index}] = cycle.end_s;
    } else if (ev.channel_index == channel_of<com_prediction_t>::index) {
      if (!reader.decode(ev, pred)) continue;
      const auto it = cycle_end_s.find({pred.side, pred.cycle_index - 1});
      const double start = it != cycle_end_s.end() ? it->second : static_cast<double>(pred.utime) * 1e-6;
      if (!std::isfinite(pred.duration_s) || !(pred.duration_s > 0)) continue;
      for (size_t w = 0; w < windows.size(); ++w) {
        if (start > windows[w].end_s || start + pred.duration_s < windows[w].start_s) continue;
        Predicted p;
        p.start_s = start;
        double t = start;
        for (int i = 0; i < 100; ++i) {
          p.t_s.push_back(t);
          p.height_m.push_back(pred.height_norm[i] * pred.body_height_m);
          if (i < 99) t += pred.dt_s[i];
        }
        predicted[w].push_back(std::move(p));
      }
    }
  }
  for (const auto& issue : reader.issues()) out.issues.push_back(issue.text);

  for (size_t w = 0; w < windows.size(); ++w) {
    auto& tr = out.traces[w];
    auto& cycles = predicted[w];
    std::stable_sort(cycles.begin(), cycles.end(),
                     [](const Predicted& a, const Predicted& b) { return a.start_s < b.start_s; });
    tr.predictions = static_cast<int>(cycles.size());
    Decimator dec;
    double last_t = -INFINITY;
    for (size_t k = 0; k < cycles.size(); ++k) {
      // A newer prediction replaces the rest of the previous predicted cycle,
      // as the lift trajectory does when it blends the next cycle in.
      const double until = k + 1 < cycles.size() ? cycles[k + 1].start_s : INFINITY;
      const auto& c = cycles[k];
      if (!tr.predicted_t_s.empty() && c.t_s.front() - last_t > 3 * period) {
        tr.predicted_t_s.push_back(0.5 * (last_t + c.t_s.front()));  // a gap, not a line across it
        tr.predicted_m.push_back(analysis::kNaN);
      }
      for (size_t i = 0; i < c.t_s.size(); ++i) {
        const double t = c.t_s[i];
        if (t >= until) break;
        if (t < windows[w].start_s - 1e-6 || t > windows[w].end_s + 1e-6) continue;
        // One step of a cycle is ~11 ms; keep every point at the grid rate.
        const size_t before = tr.predicted_t_s.size();
        dec.add(t, c.height_m[i], period, tr.predicted_t_s, tr.predicted_m);
        if (tr.predicted_t_s.size() > before) last_t = t;
      }
    }
    double sc = 0, sp = 0;
    int nc = 0, np = 0;
    for (double v : tr.commanded_m) if (std::isfinite(v)) { sc += v; ++nc; }
    for (double v : tr.predicted_m) if (std::isfinite(v)) { sp += v; ++np; }
    if (nc > 0 && np > 0) tr.offset_m = sc / nc - sp / np;
  }
  return out;
}

}  // namespace bws::report
