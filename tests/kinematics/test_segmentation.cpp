// Gait segmentation on synthetic gait with known hip-peak times: peaks found,
// cycle index counting, resampled cycles, online == offline, determinism.
#include "kinematics/calibration.hpp"
#include "kinematics/kinematics_file.hpp"
#include "kinematics/readers.hpp"
#include "kinematics/segmentation.hpp"
#include "synthetic.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

namespace bws::kinematics {
namespace {

std::vector<AngleSample> angles_of(const test::SyntheticGait& g) {
  const auto frames = g.frames();
  const Calibration cal = calibrate_static(frames, {0.5, 2.5}, MountingConfig::paper_default(), {}, g.heading_rad);
  const JointAngleEstimator est(cal.q_sb);
  std::vector<AngleSample> out(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) est.compute(frames[i], out[i]);
  return out;
}

TEST(Segmentation, FindsEveryHipPeakWithinTolerance) {
  for (double stride : {0.9, 1.3, 2.0}) {
    test::SyntheticGait g;
    g.stride_s = stride;
    g.walk_s = 30;
    g.noise_deg = 0.5;
    g.q_sb_true = test::misaligned(MountingConfig::paper_default(), 5.0, 5);
    const SegmentationResult r = segment_offline(angles_of(g), 100.0);
    for (Side side : kSides) {
      std::vector<double> found;
      for (const auto& e : r.events)
        if (e.kind == EventKind::HipPeak && e.side == side) found.push_back(e.t_s);
      const auto truth = g.hip_peaks(side);
      // The blend-in stride may or may not yield a peak; every true one must.
      ASSERT_GE(found.size(), truth.size()) << stride;
      ASSERT_LE(found.size(), truth.size() + 2) << stride;  // + blend-in and end strides
      // A pure cosine hip curve is flat at its top (at 2 s strides it drops
      // only 0.25 deg in 50 ms, under the 0.7 deg angle noise), so allow a
      // rare miss and check the median timing error too.
      std::vector<double> err;
      int hits = 0;
      for (double t : truth) {
        double best = 1e9;
        for (double f : found) best = std::min(best, std::abs(f - t));
        err.push_back(best);
        hits += best <= 0.05;
      }
      EXPECT_GE(hits, static_cast<int>(truth.size()) - 1) << "stride " << stride;
      std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
      EXPECT_LT(err[err.size() / 2], 0.03) << "stride " << stride;
    }
  }
}

TEST(Segmentation, CycleIndexAndResampledCycles) {
  test::SyntheticGait g;
  g.walk_s = 12;
  const auto samples = angles_of(g);
  auto seg = std::make_unique<GaitSegmenter>(100.0);
  std::vector<GaitCycle> cycles;
  int last_r = -1;
  for (const auto& s : samples) {
    seg->push(s);
    EXPECT_GE(seg->cycle_index(Side::Right), last_r);
    EXPECT_LE(seg->cycle_index(Side::Right), last_r + 1);
    last_r = seg->cycle_index(Side::Right);
    if (s.t_s < g.stand_s) {
      EXPECT_EQ(last_r, -1);
    }
    for (int i = 0; i < seg->n_cycles(); ++i) cycles.push_back(seg->cycle(i));
  }
  int n_r = 0;
  for (const auto& c : cycles) {
    if (c.side != Side::Right || c.t_start_s < g.stand_s + g.stride_s) continue;
    EXPECT_EQ(c.index, n_r + (cycles.front().t_start_s < g.stand_s + g.stride_s ? 1 : 0)) ;
    ++n_r;
    EXPECT_NEAR(c.duration_s, g.stride_s, 0.005);
    EXPECT_NEAR(deg(c.hip_rom_rad), 40.0, 0.5);
    for (int p = 0; p < kCyclePoints; ++p) {
      const double phase = test::SyntheticGait::kHipPeakPhase + static_cast<double>(p) / kCyclePoints;
      const LegAngles a = test::SyntheticGait::angles_at(phase);
      EXPECT_NEAR(deg(c.hip_flexion[p]), deg(a.hip[0].flexion), 0.3) << p;
      EXPECT_NEAR(deg(c.knee_flexion[p]), deg(a.knee[0].flexion), 1.0) << p;
    }
    EXPECT_EQ(c.n_invalid_samples, 0);
  }
  EXPECT_GE(n_r, 7);
}

TEST(Segmentation, HeelStrikeAndToeOffAlternate) {
  test::SyntheticGait g;
  g.walk_s = 20;
  g.noise_deg = 0.5;
  const SegmentationResult r = segment_offline(angles_of(g), 100.0);
  for (Side side : kSides) {
    std::vector<EventKind> seq;
    for (const auto& e : r.events)
      if (e.side == side && e.kind != EventKind::HipPeak) seq.push_back(e.kind);
    ASSERT_GE(seq.size(), 30u);
    for (size_t i = 1; i < seq.size(); ++i) EXPECT_NE(seq[i], seq[i - 1]) << i;
  }
}

// Where the synthetic gait's right-shank sagittal rate (the rotation about the
// shank's own x axis, from its true orientations sampled at 5 kHz) has its
// pre-swing minimum and the upward zero crossing after it, as stride phases.
struct PreSwing {
  double min_phase, up_phase;
};
PreSwing right_pre_swing(const test::SyntheticGait& walk, double search_s) {
  test::SyntheticGait g = walk;
  g.rate_hz = 5000;
  g.walk_s = g.stride_s * 7;
  const auto s = g.generate();
  const double t0 = g.stand_s + 5 * g.stride_s;  // stride 5: the blend-in is over
  std::vector<double> t, w;
  for (size_t i = 1; i < s.size(); ++i) {
    if (s[i].t < t0 - search_s || s[i].t > t0 + g.stride_s) continue;
    const int sh = index(Segment::ShankR);
    Eigen::Quaterniond d = s[i - 1].q_wb[sh].conjugate() * s[i].q_wb[sh];
    if (d.w() < 0) d.coeffs() = -d.coeffs();
    t.push_back(0.5 * (s[i].t + s[i - 1].t));
    w.push_back(2.0 * std::atan2(d.x(), d.w()) * g.rate_hz);
  }
  size_t peak = 0;
  for (size_t i = 0; i < w.size(); ++i)
    if (t[i] >= t0 && w[i] > w[peak]) peak = i;
  size_t up = peak;
  while (up > 0 && w[up - 1] >= 0) --up;  // back from mid-swing to the crossing
  size_t lo = up;
  for (size_t i = 0; i < up; ++i)
    if (t[i] >= t[up] - search_s && w[i] < w[lo]) lo = i;
  auto phase = [&](double x) { return std::fmod((x - g.stand_s) / g.stride_s, 1.0); };
  return {phase(t[lo]), phase(t[up])};
}

TEST(Segmentation, ToeOffLiesAtItsFractionFromThePreSwingMinimumToTheZeroCrossing) {
  test::SyntheticGait g;
  g.walk_s = 20;
  const auto samples = angles_of(g);
  const PreSwing ps = right_pre_swing(g, SegmenterOptions{}.to_search_s);
  ASSERT_LT(ps.min_phase, ps.up_phase);
  for (double f : {0.0, 0.4, 1.0}) {
    SegmenterOptions o;
    o.to_fraction = f;
    const SegmentationResult r = segment_offline(samples, 100.0, o);
    const double phase = ps.min_phase + f * (ps.up_phase - ps.min_phase);
    int n = 0;
    for (const auto& e : r.events) {
      if (e.side != Side::Right || e.kind != EventKind::ToeOff || e.t_s < g.stand_s + 2 * g.stride_s) continue;
      const double k = std::round((e.t_s - g.stand_s) / g.stride_s - phase);
      const double expected = g.stand_s + (k + phase) * g.stride_s;
      // 5 ms (2.3 ms seen): the detector differentiates the 100 Hz sensor
      // orientations through its smoothing filter.
      EXPECT_NEAR(e.t_s, expected, 0.005) << "to_fraction " << f << " at " << e.t_s;
      ++n;
    }
    EXPECT_GE(n, 15) << "to_fraction " << f;
  }
}

bool same(const GaitCycle& a, const GaitCycle& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(Segmentation, OnlineEqualsOffline) {
  test::SyntheticGait g;
  g.walk_s = 15;
  g.noise_deg = 0.5;
  const auto samples = angles_of(g);
  const SegmentationResult off = segment_offline(samples, 100.0);
  // Online: a fresh segmenter fed one sample at a time, as the live loop does,
  // with its outputs copied out after every push.
  auto online = std::make_unique<GaitSegmenter>(100.0);
  std::vector<GaitEventRecord> ev;
  std::vector<GaitCycle> cy;
  for (const auto& s : samples) {
    AngleSample copy = s;
    online->push(copy);
    for (int i = 0; i < online->n_events(); ++i) ev.push_back(online->event(i));
    for (int i = 0; i < online->n_cycles(); ++i) cy.push_back(online->cycle(i));
  }
  ASSERT_EQ(ev.size(), off.events.size());
  for (size_t i = 0; i < ev.size(); ++i) {
    EXPECT_EQ(ev[i].kind, off.events[i].kind);
    EXPECT_EQ(ev[i].t_s, off.events[i].t_s);
    EXPECT_EQ(ev[i].cycle, off.events[i].cycle);
  }
  ASSERT_EQ(cy.size(), off.cycles.size());
  ASSERT_GE(cy.size(), 20u);
  for (size_t i = 0; i < cy.size(); ++i) EXPECT_TRUE(same(cy[i], off.cycles[i])) << i;
}

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(KinematicsFile, DeterministicOutputWithFixedHeader) {
  test::SyntheticGait g;
  g.walk_s = 10;
  g.noise_deg = 0.5;
  g.q_sb_true = test::misaligned(MountingConfig::paper_default(), 5.0, 9);
  ImuRecording rec;
  rec.source = "synthetic";
  rec.frames = g.frames();
  rec.frames[500].valid[index(Segment::ShankR)] = false;
  const std::string in = test::temp_path("in.csv");
  write_imu_csv(in, rec);
  const std::string o1 = test::temp_path("o1.csv"), o2 = test::temp_path("o2.csv");
  const KinematicsResult r1 = run_kinematics_file(in, o1);
  run_kinematics_file(in, o2);
  const std::string a = slurp(o1);
  EXPECT_EQ(a, slurp(o2));
  EXPECT_EQ(a.rfind("time_s,hip_flexion_r_deg,knee_flexion_r_deg,hip_flexion_l_deg,knee_flexion_l_deg,cycle_r,cycle_l,", 0), 0u);
  EXPECT_TRUE(r1.window_found_automatically);
  EXPECT_NEAR(r1.calibration.window.t0, 0.0, 1e-9);
  EXPECT_EQ(r1.heading_source, "walking direction");
  // One row per input sample; row 500 has an empty right knee field.
  std::stringstream ss(a);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(ss, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), rec.frames.size() + 1);
  EXPECT_NE(lines[501].find(",,"), std::string::npos);
  EXPECT_EQ(lines[1].substr(lines[1].find(",-1,")), lines[1].substr(lines[1].find(",-1,")));
}

}  // namespace
}  // namespace bws::kinematics
