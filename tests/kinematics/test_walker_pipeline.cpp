// End to end: virtual walker -> simulated IMUs (Measure noise) -> calibration
// -> angles -> cycles, across speeds and profiles; determinism.
#include "kinematics/kinematics_file.hpp"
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

// VCHA follows one leg, so the waist and that leg's two sensors are a
// complete recording for it: the pipeline (bws kinematics) calibrates the
// worn sensors, takes the heading from that knee alone, and gives that leg's
// angles and cycles as a five-sensor recording does; the other leg's stay
// empty.
TEST(WalkerPipeline, ARecordingOfOneLegGivesThatLegsAnglesAndCycles) {
  subject::WalkerConfig cfg;
  cfg.speed_mps = 1.0;
  cfg.profile = subject::Profile::Hemiplegic;
  const auto full = test::run_walker(cfg, test::measure_noise(), 23, 30.0);
  for (Side worn_side : kSides) {
    const Side other = worn_side == Side::Right ? Side::Left : Side::Right;
    ImuRecording rec;
    rec.source = "one-leg";
    rec.worn = kAllSensors;
    rec.worn[index(thigh(other))] = rec.worn[index(bws::shank(other))] = false;
    rec.frames = full.frames;
    for (ImuFrame& f : rec.frames) {
      f.valid[index(thigh(other))] = f.valid[index(bws::shank(other))] = false;
      f.q_ws[index(thigh(other))] = f.q_ws[index(bws::shank(other))] = Eigen::Quaterniond::Identity();
    }
    for (size_t i = 0; i < rec.frames.size(); ++i) rec.line.push_back(static_cast<long>(i) + 2);
    check_timing(rec);
    for (bool functional : {false, true}) {
      KinematicsOptions opt;
      opt.calibration_window = TimeWindow{0.5, cfg.stand_s - 0.2};
      opt.functional_calibration = functional;
      const KinematicsResult r = process_recording(rec, opt);
      const std::string what = std::string(side_word(worn_side)) + " leg only" + (functional ? ", functional" : "");
      EXPECT_EQ(r.heading_source, "walking direction") << what;
      EXPECT_TRUE(any_of(r.warnings.begin(), r.warnings.end(), [&](const std::string& w) {
        return w == std::string("one-leg: a recording of the ") + side_word(worn_side) + " leg only (no " +
                        segment_name(thigh(other)) + " or " + segment_name(bws::shank(other)) + " sensor): the " +
                        side_word(other) + " leg's angles stay empty";
      })) << what;
      const int k = index(worn_side);
      double se_h = 0, se_k = 0;
      int n = 0;
      for (size_t i = 0; i < r.samples.size(); ++i) {
        EXPECT_FALSE(r.samples[i].hip_valid[index(other)] || r.samples[i].knee_valid[index(other)]) << i;
        if (full.t[i] < cfg.stand_s + 3.0) continue;
        ASSERT_TRUE(r.samples[i].hip_valid[k] && r.samples[i].knee_valid[k]) << i;
        se_h += std::pow(deg(r.samples[i].angles.hip[k].flexion - full.truth[i].hip[k].flexion), 2);
        se_k += std::pow(deg(r.samples[i].angles.knee[k].flexion - full.truth[i].knee[k].flexion), 2);
        ++n;
      }
      // The five-sensor bounds of SegmentsAcrossSpeedsAndProfiles.
      EXPECT_LT(std::sqrt(se_h / n), 0.7) << what;
      EXPECT_LT(std::sqrt(se_k / n), 1.2) << what;
      int cycles = 0, full_cycles = 0;
      for (const auto& c : r.segmentation.cycles) {
        EXPECT_EQ(c.side, worn_side) << what;
        ++cycles;
      }
      for (const auto& c : full.seg.cycles) full_cycles += c.side == worn_side;
      EXPECT_GE(full_cycles, 20);
      EXPECT_EQ(cycles, full_cycles) << what;
    }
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
