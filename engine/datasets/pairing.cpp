#include "datasets/pairing.hpp"
#include "core/text.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bws::datasets {

kinematics::AngleSample truth_sample(const subject::WalkerSample& s) {
  kinematics::AngleSample a;
  a.t_s = s.t_s;
  a.q_wb = s.q_wb;
  a.segment_valid.fill(true);
  a.angles = s.angles;
  a.hip_valid = {true, true};
  a.knee_valid = {true, true};
  return a;
}

void check_series(const Series& s) {
  if (s.t.size() != s.v.size())
    throw Error(s.source + ": " + std::to_string(s.t.size()) + " times but " + std::to_string(s.v.size()) + " values");
  if (s.t.size() < 2) throw Error(s.source + ": fewer than 2 samples");
  for (size_t i = 0; i < s.t.size(); ++i) {
    if (!std::isfinite(s.t[i]) || !std::isfinite(s.v[i]))
      throw Error(s.source + ": sample " + std::to_string(i) + " is not finite (t = " + formatted("%.9g", s.t[i]) +
                  ", value = " + formatted("%.9g", s.v[i]) + ")");
    if (i > 0 && !(s.t[i] > s.t[i - 1]))
      throw Error(s.source + ": time is not increasing at sample " + std::to_string(i) + " (" + formatted("%.9g", s.t[i - 1]) +
                  " then " + formatted("%.9g", s.t[i]) + " s)");
  }
}

double interpolate(const Series& s, double t) {
  if (s.t.empty() || t < s.t.front() || t > s.t.back())
    throw Error(s.source + ": time " + formatted("%.9g", t) + " s is outside the reference (" +
                (s.t.empty() ? std::string("empty") : formatted("%.9g", s.t.front()) + " .. " + formatted("%.9g", s.t.back()) + " s") + ")");
  const size_t hi = static_cast<size_t>(std::upper_bound(s.t.begin(), s.t.end(), t) - s.t.begin());
  if (hi >= s.t.size()) return s.v.back();  // t == last time
  const size_t lo = hi - 1;
  const double w = (t - s.t[lo]) / (s.t[hi] - s.t[lo]);
  return s.v[lo] + w * (s.v[hi] - s.v[lo]);
}

estimation::Curve resample(const Series& s, double t0, double t1, double scale) {
  estimation::Curve c{};
  for (int j = 0; j < estimation::kCyclePoints; ++j)
    c[static_cast<size_t>(j)] =
        static_cast<float>(interpolate(s, t0 + (t1 - t0) * j / estimation::kCyclePoints) / scale);
  return c;
}

std::vector<estimation::CyclePair> pair_cycles(const std::vector<kinematics::GaitCycle>& cycles, const Series& com_m,
                                               const PairContext& ctx, size_t max_pairs) {
  BWS_DEMAND(ctx.height_m > 0 && static_cast<bool>(ctx.speed_mps));
  std::vector<const kinematics::GaitCycle*> side;
  for (const auto& c : cycles)
    if (c.side == ctx.side) side.push_back(&c);
  std::vector<estimation::CyclePair> out;
  for (size_t i = 0; i + 1 < side.size() && out.size() < max_pairs; ++i) {
    const kinematics::GaitCycle& k = *side[i];
    const kinematics::GaitCycle& n = *side[i + 1];
    if (k.t_start_s < ctx.min_start_s) continue;
    // Adjacent: the next index and a shared hip peak (1 us tolerance).
    if (n.index != k.index + 1 || std::abs(n.t_start_s - k.t_end_s) > 1e-6) continue;
    if (k.n_invalid_samples > 0 || n.n_invalid_samples > 0) continue;
    if (n.t_start_s < com_m.t.front() || n.t_end_s > com_m.t.back()) continue;
    estimation::CyclePair p;
    p.subject = ctx.subject;
    p.profile = ctx.profile;
    p.side = static_cast<uint8_t>(index(ctx.side));
    p.cycle = k.index;
    p.speed_mps = static_cast<float>(ctx.speed_mps(k.t_start_s, k.t_end_s));
    p.height_m = static_cast<float>(ctx.height_m);
    p.leg_ratio = static_cast<float>(ctx.leg_ratio);
    p.duration_s = static_cast<float>(k.duration_s);
    p.next_duration_s = static_cast<float>(n.duration_s);
    for (int j = 0; j < estimation::kCyclePoints; ++j) {
      p.hip_flexion_deg[static_cast<size_t>(j)] = static_cast<float>(deg(k.hip_flexion[static_cast<size_t>(j)]));
      p.knee_flexion_deg[static_cast<size_t>(j)] = static_cast<float>(deg(k.knee_flexion[static_cast<size_t>(j)]));
    }
    p.com_next = resample(com_m, n.t_start_s, n.t_end_s, ctx.height_m);
    out.push_back(p);
  }
  return out;
}

double series_rate_hz(const std::vector<double>& t, const std::string& source) {
  BWS_DEMAND(t.size() >= 2);
  std::vector<double> dt(t.size() - 1);
  for (size_t i = 1; i < t.size(); ++i) dt[i - 1] = t[i] - t[i - 1];
  std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
  const double rate = 1.0 / dt[dt.size() / 2];
  if (rate < 50.0 * (1.0 - 1e-6)) {
    char buf[120];
    std::snprintf(buf, sizeof buf, ": sampling rate %.1f Hz is below the 50 Hz the segmentation needs", rate);
    throw Error(source + buf);
  }
  return rate;
}

std::vector<kinematics::GaitCycle> segment_angle_series(const std::vector<double>& t,
                                                        const std::vector<LegAngles>& angles,
                                                        const std::vector<bool>& valid, const std::string& source) {
  BWS_DEMAND(t.size() == angles.size() && t.size() == valid.size());
  if (t.size() < 3) throw Error(source + ": fewer than 3 samples, no gait cycle can be found");
  std::vector<double> dt(t.size() - 1);
  for (size_t i = 1; i < t.size(); ++i) {
    dt[i - 1] = t[i] - t[i - 1];
    if (!(dt[i - 1] > 0))
      throw Error(source + ": time is not increasing at sample " + std::to_string(i) + " (" + formatted("%.9g", t[i - 1]) +
                  " then " + formatted("%.9g", t[i]) + " s)");
  }
  const double rate = series_rate_hz(t, source);
  std::vector<kinematics::AngleSample> s(t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    s[i].t_s = t[i];
    for (auto& q : s[i].q_wb) q.setIdentity();
    s[i].segment_valid.fill(valid[i]);
    s[i].angles = angles[i];
    s[i].hip_valid = {valid[i], valid[i]};
    s[i].knee_valid = {valid[i], valid[i]};
  }
  return kinematics::segment_offline(s, rate).cycles;
}

}  // namespace bws::datasets
