// CoM (mid-hip) trajectory of the walker: smoothness, vertical load, swing-foot
// clearance and agreement of the two legs' chains, per speed and profile.
// Bounds and their justification: docs/walker.md ("CoM height").
#include "walker_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace bws::subject {
namespace {

using testing::run;

struct ComFigures {
  double vz_max = 0;                    // peak |vertical CoM velocity|, m/s
  double load_min = 1e9, load_max = -1e9;  // m (g + z''), body weights, before clamping
  int clamped = 0;                      // samples where that load would be negative
  double clearance_min = 1e9;           // lowest swing-foot point above the belt, m
  double chain_gap = 0;                 // |leg_height R - L| while both feet carry load, m
};

ComFigures com_figures(double speed, Profile profile, Lovett severity, double seconds) {
  WalkerConfig c;
  c.speed_mps = speed;
  c.profile = profile;
  c.severity = severity;
  VirtualWalker w(c, 7);
  const auto r = run(c, 7, seconds);
  const double t0 = c.stand_s + 3.0 * w.nominal_stride_time_s();  // past the start-up ramp
  ComFigures f;
  const auto& s = r.samples;
  for (size_t i = 1; i + 1 < s.size(); ++i) {
    if (s[i].t_s < t0) continue;
    f.vz_max = std::max(f.vz_max, std::abs(s[i + 1].com_height_m - s[i].com_height_m) * c.rate_hz);
    const double acc = (s[i + 1].com_height_m - 2 * s[i].com_height_m + s[i - 1].com_height_m) * c.rate_hz * c.rate_hz;
    const double load = 1.0 + acc / 9.81;
    f.load_min = std::min(f.load_min, load);
    f.load_max = std::max(f.load_max, load);
    if (load < 0.0) ++f.clamped;
    for (int k = 0; k < 2; ++k) {
      if (!s[i].contact[k]) f.clearance_min = std::min(f.clearance_min, s[i].clearance_m[k]);
    }
    if (s[i].load_share[0] > 0.0 && s[i].load_share[1] > 0.0)
      f.chain_gap = std::max(f.chain_gap, std::abs(s[i].leg_height_m[0] - s[i].leg_height_m[1]));
  }
  return f;
}

TEST(WalkerCom, VerticalSpeedAndLoadAreRealisticUpTo1_2) {
  // Published peak vertical CoM speed in normal walking is ~0.2-0.3 m/s at
  // 1.2 m/s; the bound here is 0.4 m/s. Load = m (g + z''): never negative.
  struct Band { double speed, vz, load_lo, load_hi; };
  for (const Band& b : {Band{0.4, 0.4, 0.8, 1.2}, Band{0.8, 0.4, 0.55, 1.35}, Band{1.0, 0.4, 0.35, 1.5},
                        Band{1.2, 0.42, 0.12, 1.85}}) {
    const ComFigures f = com_figures(b.speed, Profile::Healthy, Lovett::IV, 40.0);
    EXPECT_LT(f.vz_max, b.vz) << b.speed;
    EXPECT_GT(f.load_min, b.load_lo) << b.speed;
    EXPECT_LT(f.load_max, b.load_hi) << b.speed;
    EXPECT_EQ(f.clamped, 0) << b.speed;
  }
  // 1.8 m/s: the stance leg's foot-flat chain itself falls faster there; the
  // smoothed CoM still reaches ~0.6 m/s (docs/walker.md).
  EXPECT_LT(com_figures(1.8, Profile::Healthy, Lovett::IV, 40.0).vz_max, 0.65);
}

TEST(WalkerCom, SwingFootStaysAboveTheBeltAndChainsAgree) {
  for (Profile p : {Profile::Healthy, Profile::Hemiplegic}) {
    for (Lovett l : {Lovett::IV, Lovett::III}) {
      if (p == Profile::Healthy && l == Lovett::III) continue;
      for (double v : {0.4, 1.0, 1.8}) {
        const ComFigures f = com_figures(v, p, l, 30.0);
        EXPECT_GE(f.clearance_min, -0.001) << v;
        EXPECT_LT(f.chain_gap, 1e-9) << v;  // both stance feet meet the same mid-hip height
      }
    }
  }
}

}  // namespace
}  // namespace bws::subject
