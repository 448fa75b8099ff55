// End to end: virtual walker -> simulated IMUs (Measure noise) -> calibration
// -> angles -> cycles, across speeds and profiles; determinism.
#include "walker_run.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace bws::kinematics {
namespace {

struct Case {
  double speed;
  subject::Profile profile;
  subject::Lovett severity;
};

TEST(WalkerPipeline, SegmentsAcrossSpeedsAndProfiles) {
  for (const Case c : {Case{0.4, subject::Profile::Healthy, subject::Lovett::IV},
                       Case{1.0, subject::Profile::Healthy, subject::Lovett::IV},
                       Case{1.8, subject::Profile::Healthy, subject::Lovett::IV},
                       Case{0.4, subject::Profile::Hemiplegic, subject::Lovett::III},
                       Case{1.0, subject::Profile::Hemiplegic, subject::Lovett::IV}}) {
    subject::WalkerConfig cfg;
    cfg.speed_mps = c.speed;
    cfg.profile = c.profile;
    cfg.severity = c.severity;
    const auto r = test::run_walker(cfg, test::measure_noise(), 17, 40.0);
    const auto sc = test::score(r, cfg.stand_s + 3.0);
    ASSERT_GE(sc.true_cycles, 30) << c.speed;
    // Small samples here (~35 cycles); the >= 400-cycle figures against the
    // Measure targets come from tests/bench/eval_segmentation.
    EXPECT_GE(sc.found, sc.true_cycles - 1) << "speed " << c.speed << " profile " << int(c.profile);
    EXPECT_LE(sc.false_boundaries, 1) << "speed " << c.speed << " profile " << int(c.profile);
    auto hs = sc.hs_err_s;
    ASSERT_FALSE(hs.empty());
    std::nth_element(hs.begin(), hs.begin() + hs.size() / 2, hs.end());
    EXPECT_LT(hs[hs.size() / 2], 0.035) << "median heel-strike error, speed " << c.speed;
    // Toe-off, signed: the published pre-swing-minimum rule comes 75-145 ms
    // early on these cases; the default fraction toward the zero crossing
    // brings the median within 40 ms (eval_segmentation: all speeds).
    auto to = sc.to_signed_s;
    // Not every toe-off is found: the paretic side of Lovett III at 0.4 m/s
    // misses about one in three (a known shortfall, docs/kinematics.md).
    ASSERT_GE(static_cast<int>(to.size()), 20) << "toe-offs matched, speed " << c.speed;
    std::nth_element(to.begin(), to.begin() + to.size() / 2, to.end());
    EXPECT_NEAR(to[to.size() / 2], 0.0, 0.045) << "median toe-off error, speed " << c.speed;
    // Flexion accuracy after the walk starts.
    double se_h = 0, se_k = 0;
    int n = 0;
    for (size_t i = 0; i < r.t.size(); ++i) {
      if (r.t[i] < cfg.stand_s + 3.0) continue;
      for (int k = 0; k < 2; ++k) {
        se_h += std::pow(deg(r.angles[i].angles.hip[k].flexion - r.truth[i].hip[k].flexion), 2);
        se_k += std::pow(deg(r.angles[i].angles.knee[k].flexion - r.truth[i].knee[k].flexion), 2);
        ++n;
      }
    }
    EXPECT_LT(std::sqrt(se_h / n), 0.7) << c.speed;
    EXPECT_LT(std::sqrt(se_k / n), 1.2) << c.speed;
  }
}

TEST(WalkerPipeline, SameSeedSameEventsAndCycles) {
  subject::WalkerConfig cfg;
  const auto a = test::run_walker(cfg, test::measure_noise(), 5, 15.0);
  const auto b = test::run_walker(cfg, test::measure_noise(), 5, 15.0);
  const auto c = test::run_walker(cfg, test::measure_noise(), 6, 15.0);
  ASSERT_EQ(a.seg.events.size(), b.seg.events.size());
  for (size_t i = 0; i < a.seg.events.size(); ++i) EXPECT_EQ(a.seg.events[i].t_s, b.seg.events[i].t_s);
  ASSERT_EQ(a.seg.cycles.size(), b.seg.cycles.size());
  for (size_t i = 0; i < a.seg.cycles.size(); ++i) EXPECT_EQ(a.seg.cycles[i].hip_flexion, b.seg.cycles[i].hip_flexion);
  bool differs = a.seg.events.size() != c.seg.events.size();
  for (size_t i = 0; !differs && i < a.seg.events.size(); ++i) differs = a.seg.events[i].t_s != c.seg.events[i].t_s;
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace bws::kinematics
