// Cycle pairing: inputs from cycle k, target = reference over the DETECTED
// boundaries of cycle k+1, checked against the walker truth interpolated here
// by hand; recorded-data conversion from a kinematics CSV + reference CSV.
#include "core/error.hpp"
#include "core/rotation.hpp"
#include "datasets/pairing.hpp"
#include "datasets/recorded.hpp"
#include "kinematics/segmentation.hpp"
#include "subject/walker.hpp"

#include "error_text.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace bws::datasets {
namespace {

using test::message;

kinematics::GaitCycle cycle(Side s, int index, double t0, double t1) {
  kinematics::GaitCycle c;
  c.side = s;
  c.index = index;
  c.t_start_s = t0;
  c.t_end_s = t1;
  c.duration_s = t1 - t0;
  for (int j = 0; j < kinematics::kCyclePoints; ++j) {
    c.hip_flexion[j] = rad(index + 0.1 * j);
    c.knee_flexion[j] = rad(-index - 0.2 * j);
  }
  return c;
}

Series ramp_reference() {
  Series s;
  s.source = "ref";
  for (int i = 0; i <= 1000; ++i) {
    s.t.push_back(0.01 * i);
    s.v.push_back(0.9 + 0.03 * std::sin(0.013 * i * i));  // not linear, so interpolation is tested
  }
  return s;
}

TEST(Pairing, TargetSpansNextDetectedCycle) {
  const Series ref = ramp_reference();
  std::vector<kinematics::GaitCycle> cs = {cycle(Side::Right, 0, 1.003, 2.117), cycle(Side::Left, 0, 1.5, 2.6),
                                           cycle(Side::Right, 1, 2.117, 3.251), cycle(Side::Right, 2, 3.251, 4.4),
                                           cycle(Side::Right, 4, 5.5, 6.6),  // index gap: 3 missed
                                           cycle(Side::Right, 5, 6.6, 7.7)};
  cs[3].n_invalid_samples = 0;
  PairContext ctx;
  ctx.subject = 4;
  ctx.side = Side::Right;
  ctx.height_m = 1.8;
  ctx.leg_ratio = 0.52;
  ctx.speed_mps = [](double t0, double t1) { return t0 + t1; };  // identifies the cycle it was asked for
  const auto pairs = pair_cycles(cs, ref, ctx);
  // (0,1), (1,2), (4,5); (2,4) is not adjacent.
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0].cycle, 0);
  EXPECT_EQ(pairs[1].cycle, 1);
  EXPECT_EQ(pairs[2].cycle, 4);
  const auto& p = pairs[1];
  EXPECT_FLOAT_EQ(p.speed_mps, 2.117f + 3.251f);
  EXPECT_FLOAT_EQ(p.duration_s, 3.251f - 2.117f);
  EXPECT_FLOAT_EQ(p.next_duration_s, 4.4f - 3.251f);
  EXPECT_FLOAT_EQ(p.hip_flexion_deg[30], 1 + 3.0f);
  EXPECT_FLOAT_EQ(p.knee_flexion_deg[30], -1 - 6.0f);
  for (int j = 0; j < 100; ++j) {
    const double t = 3.251 + (4.4 - 3.251) * j / 100.0;
    const int i = static_cast<int>(std::floor(t / 0.01));
    const double w = (t - 0.01 * i) / 0.01;
    const double by_hand = (ref.v[i] * (1 - w) + ref.v[i + 1] * w) / 1.8;
    EXPECT_NEAR(p.com_next[j], by_hand, 1e-7) << j;
  }
  // Invalid samples in k+1 drop the pair; min_start_s drops early cycles.
  cs[3].n_invalid_samples = 2;
  EXPECT_EQ(pair_cycles(cs, ref, ctx).size(), 2u);
  ctx.min_start_s = 2.0;
  EXPECT_EQ(pair_cycles(cs, ref, ctx).size(), 1u);
}

TEST(Pairing, SeriesChecks) {
  Series s{"ref.csv", {0.0, 0.01, 0.01}, {1, 1, 1}};
  EXPECT_EQ(message([&] { check_series(s); }), "ref.csv: time is not increasing at sample 2 (0.01 then 0.01 s)");
  s = ramp_reference();
  EXPECT_EQ(message([&] { interpolate(s, 10.5); }), "ref: time 10.5 s is outside the reference (0 .. 10 s)");
}

// The walker's true angles through the segmenter; the target must be the
// walker's own CoM truth at the detected k+1 boundaries, interpolated here.
TEST(Pairing, AgainstWalkerTruth) {
  subject::WalkerConfig cfg;
  cfg.speed_mps = 1.2;
  cfg.stand_s = 2.0;
  subject::VirtualWalker w(cfg, 11);
  Series com{"truth", {}, {}};
  std::vector<kinematics::AngleSample> samples;
  for (int i = 0; i < 2500; ++i) {
    const auto& s = w.step();
    com.t.push_back(s.t_s);
    com.v.push_back(s.com_height_m);
    samples.push_back(truth_sample(s));
  }
  const auto cycles = kinematics::segment_offline(samples, 100.0).cycles;
  PairContext ctx;
  ctx.side = Side::Left;
  ctx.height_m = cfg.body.height_m;
  ctx.leg_ratio = cfg.body.leg_ratio;
  ctx.min_start_s = 5.0;
  ctx.speed_mps = [](double, double) { return 1.2; };
  const auto pairs = pair_cycles(cycles, com, ctx);
  ASSERT_GE(pairs.size(), 10u);
  for (const auto& p : pairs) {
    const kinematics::GaitCycle *k = nullptr, *n = nullptr;
    for (const auto& c : cycles) {
      if (c.side != Side::Left) continue;
      if (c.index == p.cycle) k = &c;
      if (c.index == p.cycle + 1) n = &c;
    }
    ASSERT_TRUE(k && n);
    EXPECT_GE(k->t_start_s, 5.0);
    EXPECT_FLOAT_EQ(p.hip_flexion_deg[17], static_cast<float>(deg(k->hip_flexion[17])));
    for (int j = 0; j < 100; j += 7) {
      const double t = n->t_start_s + n->duration_s * j / 100.0;
      const size_t i = static_cast<size_t>(std::floor(t * 100.0 + 1e-9));
      const double w01 = (t - com.t[i]) / (com.t[i + 1] - com.t[i]);
      const double h = com.v[i] + w01 * (com.v[i + 1] - com.v[i]);
      EXPECT_NEAR(p.com_next[j] * cfg.body.height_m, h, 2e-6) << "cycle " << p.cycle << " point " << j;
    }
  }
}

TEST(Recorded, KinematicsCsvPlusReference) {
  // A kinematics-format CSV (right side from a walker's true angles, left empty
  // = invalid) and a reference CSV; the conversion must give the pairs the
  // direct path gives, to the CSV's print precision.
  subject::WalkerConfig cfg;
  cfg.stand_s = 1.0;
  subject::VirtualWalker w(cfg, 3);
  const std::string a = ::testing::TempDir() + "bws_ds_angles.csv", r = ::testing::TempDir() + "bws_ds_ref.csv";
  std::FILE* fa = std::fopen(a.c_str(), "w");
  std::FILE* fr = std::fopen(r.c_str(), "w");
  std::fputs("time_s,hip_flexion_r_deg,knee_flexion_r_deg,hip_flexion_l_deg,knee_flexion_l_deg,cycle_r,cycle_l\n", fa);
  std::fputs("time_s,com_height_m\n", fr);
  for (int i = 0; i < 2000; ++i) {
    const auto& s = w.step();
    std::fprintf(fa, "%.6f,%.6f,%.6f,,,%d,%d\n", s.t_s, deg(s.angles.hip[0].flexion), deg(s.angles.knee[0].flexion),
                 s.cycle[0], s.cycle[1]);
    std::fprintf(fr, "%.6f,%.9f\n", s.t_s, s.com_height_m);
  }
  std::fclose(fa);
  std::fclose(fr);
  RecordedSubject subj;
  subj.subject = 9;
  subj.height_m = 1.70;
  subj.leg_length_m = 0.901;
  subj.speed_mps = 1.0;
  subj.side = Side::Right;
  const auto d = dataset_from_kinematics_csv(a, r, subj);
  ASSERT_GE(d.pairs.size(), 12u);
  for (const auto& p : d.pairs) {
    EXPECT_EQ(p.subject, 9);
    EXPECT_EQ(p.profile, estimation::SubjectProfile::Recorded);
    EXPECT_EQ(p.side, 0);
    EXPECT_NEAR(p.leg_ratio, 0.901 / 1.70, 1e-7);
    EXPECT_GT(p.com_next[0] * 1.70, 0.85);
    EXPECT_LT(p.com_next[0] * 1.70, 0.92);
  }
  subj.side = Side::Left;  // all-empty columns: that leg was not recorded (before: "no usable pair")
  EXPECT_EQ(message([&] { dataset_from_kinematics_csv(a, r, subj); }),
            a + ": column 'hip_flexion_l_deg' has no angle in any of its 2000 rows: side l was not recorded (a "
                "recording of the other leg only?); --side chooses the side");
  // Missing column and non-monotonic time name file and line.
  std::FILE* fb = std::fopen(r.c_str(), "w");
  std::fputs("time_s,pelvis_height_m\n0,0.9\n0.01,0.9\n", fb);
  std::fclose(fb);
  subj.side = Side::Right;
  EXPECT_EQ(message([&] { dataset_from_kinematics_csv(a, r, subj); }),
            r + ":1: missing column 'com_height_m' (header: time_s,pelvis_height_m)");
  fb = std::fopen(r.c_str(), "w");
  std::fputs("time_s,com_height_m\n0,0.9\n0.02,0.9\n0.01,0.9\n", fb);
  std::fclose(fb);
  EXPECT_EQ(message([&] { dataset_from_kinematics_csv(a, r, subj); }),
            r + ":4: column 'time_s' is not increasing (0.020000 then 0.010000)");
  // An infinite time (it would pass the ordering check) and an angle no
  // Euler angle can be.
  fb = std::fopen(r.c_str(), "w");
  std::fputs("time_s,com_height_m\n0,0.9\n0.01,0.9\ninf,0.9\n", fb);
  std::fclose(fb);
  EXPECT_EQ(message([&] { dataset_from_kinematics_csv(a, r, subj); }),
            r + ":4: column 'time_s': 'inf' is not a finite number");
  {
    std::ifstream in(a);
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    const size_t row2 = s.find('\n', s.find('\n') + 1) + 1;  // the second data row, file line 3
    const size_t cell = s.find(',', row2) + 1;                 // its hip_flexion_r_deg
    s.replace(cell, s.find(',', cell) - cell, "3625.5");
    std::ofstream(a) << s;
  }
  fb = std::fopen(r.c_str(), "w");
  std::fputs("time_s,com_height_m\n0,0.9\n0.01,0.9\n", fb);
  std::fclose(fb);
  EXPECT_EQ(message([&] { dataset_from_kinematics_csv(a, r, subj); }),
            a + ":3: column 'hip_flexion_r_deg': 3625.5 is not a joint angle in degrees (outside -180..180)");
  subj.speed_mps = 4;
  EXPECT_EQ(message([&] { dataset_from_kinematics_csv(a, r, subj); }),
            "recorded subject: speed_mps = 4.000000 is outside 0.100000 .. 3.000000");
}

}  // namespace
}  // namespace bws::datasets

namespace bws::datasets {
namespace {

// OpenSim's gait2392 example motion is sampled at exactly 50 Hz; its times,
// parsed from "0.02", "0.04", ..., step by a hair more than 1/50 s. Such a
// file is at 50 Hz, not below it; 49.9 Hz is.
TEST(SeriesRate, ExactlyFiftyHertzFromTextPassesAndBelowIsRefused) {
  std::vector<double> t;
  for (const char* s : {"0.02", "0.04", "0.06", "0.08", "0.1", "0.12", "0.14"}) t.push_back(std::stod(s));
  ASSERT_LT(1.0 / (t[4] - t[3]), 50.0);  // the median step, as parsed
  EXPECT_NEAR(series_rate_hz(t, "f.mot"), 50.0, 1e-6);
  std::vector<double> slow;
  for (int i = 0; i < 7; ++i) slow.push_back(i / 49.9);
  EXPECT_EQ(test::message([&] { series_rate_hz(slow, "g.csv"); }),
            "g.csv: sampling rate 49.9 Hz is below the 50 Hz the segmentation needs");
}

}  // namespace
}  // namespace bws::datasets
