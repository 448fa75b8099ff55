#include "analysis/gait_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace bws::analysis {
namespace {

constexpr double kMaxPairGap_s = 0.025;   // two 100 Hz steps plus jitter
constexpr double kMaxInterpGap_s = 0.05;  // a longer hole is missing data, not interpolated

auto by_time(const std::vector<TimeValue>& s, double t) {
  return std::lower_bound(s.begin(), s.end(), t, [](const TimeValue& a, double x) { return a.t_s < x; });
}

}  // namespace

MeanSd mean_sd(const std::vector<double>& values) {
  MeanSd r;
  double sum = 0.0;
  for (double v : values)
    if (std::isfinite(v)) {
      sum += v;
      ++r.n;
    }
  if (r.n == 0) return r;
  r.mean = sum / r.n;
  if (r.n < 2) return r;
  double ss = 0.0;
  for (double v : values)
    if (std::isfinite(v)) ss += (v - r.mean) * (v - r.mean);
  r.sd = std::sqrt(ss / (r.n - 1));
  return r;
}

Curve curve_of(const std::vector<std::array<double, kCurvePoints>>& cycles) {
  Curve c;
  c.n = static_cast<int>(cycles.size());
  std::vector<double> column(cycles.size());
  for (int i = 0; i < kCurvePoints; ++i) {
    for (size_t k = 0; k < cycles.size(); ++k) column[k] = cycles[k][static_cast<size_t>(i)];
    const MeanSd m = mean_sd(column);
    c.mean[static_cast<size_t>(i)] = m.mean;
    c.sd[static_cast<size_t>(i)] = m.sd;
  }
  return c;
}

std::vector<Stride> strides(const EventTimes& e) {
  std::vector<Stride> out;
  for (size_t k = 0; k + 1 < e.heel_strike_s.size(); ++k) {
    const double a = e.heel_strike_s[k], b = e.heel_strike_s[k + 1];
    const auto to = std::upper_bound(e.toe_off_s.begin(), e.toe_off_s.end(), a);
    if (to == e.toe_off_s.end() || *to >= b || b <= a) continue;
    out.push_back({a, *to, b});
  }
  return out;
}

EventTimes insole_events(const std::vector<FootSample>& foot, int side) {
  EventTimes e;
  const auto s = static_cast<size_t>(side);
  for (size_t i = 1; i < foot.size(); ++i) {
    if (foot[i].stance[s] && !foot[i - 1].stance[s]) e.heel_strike_s.push_back(foot[i].t_s);
    if (!foot[i].stance[s] && foot[i - 1].stance[s]) e.toe_off_s.push_back(foot[i].t_s);
  }
  return e;
}

bool sub_phases(const Stride& st, const EventTimes& contra, SubPhases& out) {
  const auto to = std::upper_bound(contra.toe_off_s.begin(), contra.toe_off_s.end(), st.heel_strike_s);
  if (to == contra.toe_off_s.end() || *to >= st.toe_off_s) return false;
  const auto hs = std::upper_bound(contra.heel_strike_s.begin(), contra.heel_strike_s.end(), *to);
  if (hs == contra.heel_strike_s.end() || *hs >= st.toe_off_s) return false;
  const double scale = 100.0 / st.duration();
  out.contra_toe_off_s = *to;
  out.contra_heel_strike_s = *hs;
  out.loading_response_pct = (*to - st.heel_strike_s) * scale;
  out.single_support_pct = (*hs - *to) * scale;
  out.pre_swing_pct = (st.toe_off_s - *hs) * scale;
  return true;
}

std::vector<TimeValue> knee_velocity(const std::vector<JointSample>& j, int side) {
  std::vector<TimeValue> v;
  const auto s = static_cast<size_t>(side);
  for (size_t i = 1; i + 1 < j.size(); ++i) {
    const double dt = j[i + 1].t_s - j[i - 1].t_s;
    if (!j[i - 1].valid[s] || !j[i + 1].valid[s] || dt <= 0.0 || dt > kMaxPairGap_s) continue;
    v.push_back({j[i].t_s, (j[i + 1].knee_flexion_deg[s] - j[i - 1].knee_flexion_deg[s]) / dt});
  }
  return v;
}

double mean_in(const std::vector<TimeValue>& series, double from, double to) {
  double sum = 0.0;
  int n = 0;
  for (auto it = by_time(series, from); it != series.end() && it->t_s < to; ++it) {
    sum += it->value;
    ++n;
  }
  return n > 0 ? sum / n : std::nan("");
}

double flexion_range(const std::vector<JointSample>& j, int side, bool hip, double from, double to) {
  const auto s = static_cast<size_t>(side);
  auto it = std::lower_bound(j.begin(), j.end(), from, [](const JointSample& a, double x) { return a.t_s < x; });
  double lo = INFINITY, hi = -INFINITY;
  int n = 0;
  for (; it != j.end() && it->t_s <= to; ++it) {
    if (!it->valid[s]) continue;
    const double v = hip ? it->hip_flexion_deg[s] : it->knee_flexion_deg[s];
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    ++n;
  }
  return n >= 3 ? hi - lo : std::nan("");
}

double interpolate(const std::vector<TimeValue>& s, double t) {
  const auto hi = by_time(s, t);
  if (hi == s.end()) return std::nan("");
  if (hi->t_s == t) return hi->value;
  if (hi == s.begin()) return std::nan("");
  const auto lo = hi - 1;
  if (hi->t_s - lo->t_s > kMaxInterpGap_s) return std::nan("");
  const double w = (t - lo->t_s) / (hi->t_s - lo->t_s);
  return (1.0 - w) * lo->value + w * hi->value;
}

}  // namespace bws::analysis
