// Virtual walker gait: events, stance, speed trends, variability, hemiplegic profile.

#include "core/rotation.hpp"
#include "subject/walker.hpp"
#include "walker_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace bws::subject {
namespace {

using testing::diffs;
using testing::event_times;
using testing::mean;
using testing::run;
using Kind = GaitEvent::Kind;

void expect_event_order(const WalkerConfig& c, uint64_t seed) {
  const auto r = run(c, seed, 60.0);
  for (Side side : kSides) {
    std::vector<GaitEvent> ev;
    for (const GaitEvent& e : r.events)
      if (e.side == side) ev.push_back(e);
    ASSERT_GT(ev.size(), 60u);
    // From the second heel strike on (past the start-up stride): HS -> TO -> hip peak, repeating.
    size_t first_hs = 0;
    for (int seen = 0; first_hs < ev.size(); ++first_hs)
      if (ev[first_hs].kind == Kind::HeelStrike && ++seen == 2) break;
    const Kind order[3] = {Kind::HeelStrike, Kind::ToeOff, Kind::HipPeak};
    int last_cycle = ev[first_hs].cycle;
    EXPECT_GE(last_cycle, 0);
    for (size_t i = first_hs; i < ev.size(); ++i) {
      ASSERT_EQ(ev[i].kind, order[(i - first_hs) % 3]) << "event " << i << " at " << ev[i].t_s << " s, speed " << c.speed_mps;
      if (ev[i].kind == Kind::HipPeak) {
        EXPECT_EQ(ev[i].cycle, last_cycle + 1);
        last_cycle = ev[i].cycle;
      } else {
        EXPECT_EQ(ev[i].cycle, last_cycle);
      }
    }
  }
}

TEST(WalkerGait, EventsComeInOrderAtAllSpeedsAndProfiles) {
  for (double v : {0.4, 0.8, 1.2, 1.8}) {
    WalkerConfig c;
    c.speed_mps = v;
    c.variability = 1.5;
    expect_event_order(c, 3);
    c.profile = Profile::Hemiplegic;
    c.severity = Lovett::IV;
    expect_event_order(c, 4);
    c.severity = Lovett::III;
    c.paretic_side = Side::Left;
    expect_event_order(c, 5);
  }
}

TEST(WalkerGait, StanceAndEventTiming) {
  WalkerConfig c;
  c.speed_mps = 1.2;
  const auto r = run(c, 8, 60.0);
  for (Side side : kSides) {
    // Stance % (HS to TO over HS to HS) at 1.2 m/s: ~60-62 % in normal gait.
    const auto hs = event_times(r, Kind::HeelStrike, side), to = event_times(r, Kind::ToeOff, side);
    std::vector<double> stance;
    for (size_t k = 0; k + 1 < hs.size(); ++k) {
      const auto it = std::upper_bound(to.begin(), to.end(), hs[k]);
      if (it != to.end() && *it < hs[k + 1]) stance.push_back((*it - hs[k]) / (hs[k + 1] - hs[k]));
    }
    // Toe-off comes from the geometry (the trailing foot leaves when even its toe
    // tip cannot reach the hip), about 2 % before the scheduled 62 %.
    EXPECT_NEAR(mean(stance), 0.60, 0.015);
  }
  // Events sit in (t - dt, t] of the sample that reports them, and only while walking.
  VirtualWalker w(c, 8);
  for (int i = 0; i < 3000; ++i) {
    const WalkerSample& s = w.step();
    for (int e = 0; e < s.n_events; ++e) {
      EXPECT_TRUE(s.walking);
      EXPECT_GT(s.events[e].t_s, s.t_s - 0.01 - 1e-12);
      EXPECT_LE(s.events[e].t_s, s.t_s + 1e-12);
      EXPECT_GE(s.events[e].t_s, c.stand_s);
    }
  }
}

TEST(WalkerGait, HipPeakEventIsTheHipFlexionMaximum) {
  WalkerConfig c;
  const auto r = run(c, 2, 30.0);
  for (const GaitEvent& e : r.events) {
    if (e.kind != Kind::HipPeak) continue;
    const auto i = static_cast<size_t>(std::llround(e.t_s * 100.0));
    if (i < 3 || i + 3 >= r.samples.size()) continue;
    const auto h = [&](size_t j) { return r.samples[j].angles.hip[index(e.side)].flexion; };
    // The nearest sample is the largest within +-30 ms.
    for (size_t j = i - 3; j <= i + 3; ++j) EXPECT_LE(h(j), h(i) + 1e-12) << "peak at " << e.t_s;
  }
}

struct Trend {
  double cadence, stride_length, hip_rom_deg, knee_rom_deg;
};

Trend measure(double speed) {
  WalkerConfig c;
  c.speed_mps = speed;
  const auto r = run(c, 12, 60.0);
  const auto hs = event_times(r, Kind::HeelStrike, Side::Right);
  const double stride = mean(diffs(hs));
  double hmin = 1e9, hmax = -1e9, kmin = 1e9, kmax = -1e9;
  for (const auto& s : r.samples) {
    if (s.t_s < 10) continue;
    hmin = std::min(hmin, deg(s.angles.hip[0].flexion));
    hmax = std::max(hmax, deg(s.angles.hip[0].flexion));
    kmin = std::min(kmin, deg(s.angles.knee[0].flexion));
    kmax = std::max(kmax, deg(s.angles.knee[0].flexion));
  }
  return {120.0 / stride, speed * stride, hmax - hmin, kmax - kmin};
}

TEST(WalkerGait, CadenceStrideLengthAndRangesRiseWithSpeed) {
  Trend prev{0, 0, 0, 0};
  for (double v : {0.4, 0.8, 1.2, 1.6, 1.8}) {
    const Trend t = measure(v);
    EXPECT_GT(t.cadence, prev.cadence) << v;
    EXPECT_GT(t.stride_length, prev.stride_length) << v;
    EXPECT_GT(t.hip_rom_deg, prev.hip_rom_deg) << v;
    EXPECT_GT(t.knee_rom_deg, prev.knee_rom_deg) << v;
    // Walk ratio (step length / cadence) about constant, ~0.006-0.007 m per step/min.
    const double walk_ratio = 0.5 * t.stride_length / t.cadence;
    EXPECT_NEAR(walk_ratio, 0.0065, 0.0004) << v;
    prev = t;
  }
  const Trend natural = measure(1.2);
  EXPECT_GT(natural.cadence, 95.0);
  EXPECT_LT(natural.cadence, 120.0);
  EXPECT_GT(natural.stride_length, 1.2);
  EXPECT_LT(natural.stride_length, 1.5);
}

double stride_cv(const WalkerConfig& c) {
  const auto r = run(c, 31, 240.0);
  const auto d = diffs(event_times(r, Kind::HeelStrike, Side::Right));
  return testing::sd(d) / mean(d);
}

TEST(WalkerGait, StrideTimeVariability) {
  WalkerConfig c;
  const double healthy = stride_cv(c);
  EXPECT_GT(healthy, 0.015);
  EXPECT_LT(healthy, 0.03);
  c.profile = Profile::Hemiplegic;
  EXPECT_GT(stride_cv(c), healthy * 1.3);
  c = WalkerConfig{};
  c.variability = 0;
  EXPECT_LT(stride_cv(c), 1e-9);
}

struct LegStats {
  double hip_rom, knee_rom, stance, knee_peak_vel;  // deg, deg, fraction, deg/s
};

LegStats leg_stats(const WalkerConfig& c, Side side) {
  const auto r = run(c, 17, 60.0);
  double hmin = 1e9, hmax = -1e9, kmin = 1e9, kmax = -1e9, vmax = 0;
  for (size_t i = 1; i < r.samples.size(); ++i) {
    if (r.samples[i].t_s < 10) continue;
    const double h = deg(r.samples[i].angles.hip[index(side)].flexion);
    const double k = deg(r.samples[i].angles.knee[index(side)].flexion);
    hmin = std::min(hmin, h), hmax = std::max(hmax, h), kmin = std::min(kmin, k), kmax = std::max(kmax, k);
    vmax = std::max(vmax, (k - deg(r.samples[i - 1].angles.knee[index(side)].flexion)) * c.rate_hz);
  }
  const auto hs = event_times(r, Kind::HeelStrike, side), to = event_times(r, Kind::ToeOff, side);
  std::vector<double> st;
  for (size_t k = 0; k + 1 < hs.size(); ++k) {
    const auto it = std::upper_bound(to.begin(), to.end(), hs[k]);
    if (it != to.end() && *it < hs[k + 1]) st.push_back((*it - hs[k]) / (hs[k + 1] - hs[k]));
  }
  return {hmax - hmin, kmax - kmin, mean(st), vmax};
}

TEST(WalkerGait, HemiplegicLegIsWeakerSlowerAndShorterInStance) {
  WalkerConfig c;
  c.speed_mps = 0.8;
  const LegStats healthy = leg_stats(c, Side::Left);
  c.profile = Profile::Hemiplegic;
  c.paretic_side = Side::Left;
  c.severity = Lovett::IV;
  const LegStats iv = leg_stats(c, Side::Left);
  const LegStats iv_other = leg_stats(c, Side::Right);
  c.severity = Lovett::III;
  const LegStats iii = leg_stats(c, Side::Left);
  EXPECT_LT(iv.hip_rom, 0.9 * healthy.hip_rom);
  EXPECT_LT(iv.knee_rom, 0.8 * healthy.knee_rom);
  EXPECT_LT(iv.stance, healthy.stance - 0.02);
  EXPECT_GT(iv_other.stance, healthy.stance + 0.02);  // the sound leg carries longer
  EXPECT_LT(iv.knee_peak_vel, 0.8 * healthy.knee_peak_vel);
  // Lovett III is the more impaired grade.
  EXPECT_LT(iii.hip_rom, iv.hip_rom);
  EXPECT_LT(iii.knee_rom, iv.knee_rom);
  EXPECT_LT(iii.stance, iv.stance);
  EXPECT_LT(iii.knee_peak_vel, iv.knee_peak_vel);
}

}  // namespace
}  // namespace bws::subject
