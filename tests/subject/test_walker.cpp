// Virtual walker: configuration checks, determinism, geometry, CoM, standing window, smoothness.

#include "core/error.hpp"
#include "core/rotation.hpp"
#include "subject/walker.hpp"
#include "walker_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace bws::subject {
namespace {

using testing::run;

void expect_error(const WalkerConfig& c, const std::string& text) {
  try {
    c.validate();
    FAIL() << "no error, expected: " << text;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(WalkerConfig, RejectsBadFieldsNamingThem) {
  WalkerConfig c;
  c.speed_mps = 2.5;
  expect_error(c, "WalkerConfig.speed_mps = 2.5 is outside 0.4 .. 1.8 m/s");
  c = WalkerConfig{};
  c.speed_mps = std::nan("");
  expect_error(c, "WalkerConfig.speed_mps = nan");
  c = WalkerConfig{};
  c.variability = -1;
  expect_error(c, "WalkerConfig.variability = -1 is outside 0 .. 3");
  c = WalkerConfig{};
  c.rate_hz = 5;
  expect_error(c, "WalkerConfig.rate_hz = 5 is outside 20 .. 1000 Hz");
  c = WalkerConfig{};
  c.body.leg_ratio = 0.7;
  expect_error(c, "Anthropometrics.leg_ratio = 0.7 is outside 0.44 .. 0.6");
  c = WalkerConfig{};
  c.body.height_m = 3.0;
  expect_error(c, "Anthropometrics.height_m = 3 is outside 1.2 .. 2.2 m");
  c = WalkerConfig{};
  c.standing.offset.knee[0].flexion = rad(45);
  expect_error(c, "WalkerConfig.standing.offset (rad) = 0.785");
  EXPECT_THROW(VirtualWalker(c, 1), Error);
}

TEST(Anthropometrics, SegmentsSumToLegLength) {
  for (double ratio : {0.48, 0.53, 0.57}) {
    Anthropometrics a;
    a.height_m = 1.82;
    a.leg_ratio = ratio;
    const BodyGeometry g = BodyGeometry::from(a);
    EXPECT_NEAR(g.thigh_m + g.shank_m + g.ankle_height_m, ratio * 1.82, 1e-12);
    EXPECT_NEAR(g.thigh_m / g.shank_m, 0.245 / 0.246, 1e-12);  // Winter proportions kept
    EXPECT_NEAR(ankle_height_above_belt(g, 0.0), g.ankle_height_m, 1e-12);
  }
}

// Bitwise comparison of the parts of a sample that carry numbers.
bool same_bytes(const WalkerSample& a, const WalkerSample& b) {
  auto eq = [](const auto& x, const auto& y) { return std::memcmp(&x, &y, sizeof(x)) == 0; };
  bool same = eq(a.t_s, b.t_s) && eq(a.com_height_m, b.com_height_m) && eq(a.heel_load_n, b.heel_load_n) &&
              eq(a.forefoot_load_n, b.forefoot_load_n) && eq(a.phase, b.phase) && eq(a.cycle, b.cycle) &&
              a.n_events == b.n_events;
  for (int i = 0; i < kNumSegments; ++i) same = same && eq(a.q_wb[i].coeffs(), b.q_wb[i].coeffs());
  for (int e = 0; e < a.n_events && same; ++e) same = eq(a.events[e].t_s, b.events[e].t_s);
  return same;
}

TEST(VirtualWalker, SameSeedSameBytesOtherSeedDiffers) {
  WalkerConfig c;
  c.profile = Profile::Hemiplegic;
  VirtualWalker a(c, 42), b(c, 42), d(c, 43);
  bool all_same = true, any_diff = false;
  for (int i = 0; i < 3000; ++i) {
    const WalkerSample& sa = a.step();
    all_same = all_same && same_bytes(sa, b.step());
    any_diff = any_diff || !same_bytes(sa, d.step());
  }
  EXPECT_TRUE(all_same);
  EXPECT_TRUE(any_diff);
}

TEST(VirtualWalker, SegmentOrientationsDecomposeToTrueAngles) {
  WalkerConfig c;
  c.profile = Profile::Hemiplegic;
  c.severity = Lovett::III;
  const auto r = run(c, 3, 20.0);
  double worst = 0;
  for (const WalkerSample& s : r.samples) {
    const Eigen::Matrix3d P = s.q_wb[index(Segment::Pelvis)].toRotationMatrix();
    for (Side side : kSides) {
      const Eigen::Matrix3d T = s.q_wb[index(thigh(side))].toRotationMatrix();
      const Eigen::Matrix3d S = s.q_wb[index(shank(side))].toRotationMatrix();
      const JointAngles h = joint_angles(Joint::Hip, side, P.transpose() * T);
      const JointAngles k = joint_angles(Joint::Knee, side, T.transpose() * S);
      const JointAngles& th = s.angles.hip[index(side)];
      const JointAngles& tk = s.angles.knee[index(side)];
      for (double e : {h.flexion - th.flexion, h.adduction - th.adduction, h.rotation - th.rotation,
                       k.flexion - tk.flexion, k.adduction - tk.adduction, k.rotation - tk.rotation})
        worst = std::max(worst, std::abs(e));
    }
  }
  EXPECT_LT(worst, 1e-12);
}

// CoM recomputed here from the segment orientations and lengths alone.
double leg_chain(const VirtualWalker& w, const WalkerSample& s, Side side) {
  const BodyGeometry& g = w.body();
  const double p = s.foot_pitch_rad[index(side)];
  // Lowest of heel, forefoot and toe tip touches the belt (1 mm smooth maxima, as documented).
  const double heel = g.ankle_height_m * std::cos(p) + g.heel_m * std::sin(p);
  const double fore = g.ankle_height_m * std::cos(p) - g.forefoot_m * std::sin(p);
  const double half = 0.5 * (heel - fore);
  const double hf = 0.5 * (heel + fore) + std::sqrt(half * half + 1e-6) - 1e-3;
  // Toe rocker once the toe joint is dorsiflexed past toe_break (log-sum-exp, 1 mm).
  const double toe = fore + g.toe_m * std::sin(-p - g.toe_break_rad);
  const double top = std::max(hf, toe);
  const double ankle = top + 1e-3 * std::log(std::exp((hf - top) / 1e-3) + std::exp((toe - top) / 1e-3));
  const Eigen::Vector3d z_shank = s.q_wb[index(shank(side))] * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d z_thigh = s.q_wb[index(thigh(side))] * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d hip_offset =
      s.q_wb[index(Segment::Pelvis)] * Eigen::Vector3d((side == Side::Right ? 0.5 : -0.5) * g.hip_width_m, 0, 0);
  return ankle + w.shank_length_m() * z_shank.z() + w.thigh_length_m() * z_thigh.z() - hip_offset.z();
}

TEST(VirtualWalker, ComHeightFollowsFromStanceLegGeometry) {
  WalkerConfig c;
  c.speed_mps = 1.3;
  VirtualWalker w(c, 11);
  int single = 0, dbl = 0;
  double worst_single = 0, worst_double = 0;
  for (int i = 0; i < 3000; ++i) {
    const WalkerSample& s = w.step();
    if (!s.walking) continue;
    if (s.contact[0] != s.contact[1] && s.load_share[s.contact[0] ? 0 : 1] == 1.0) {
      const Side st = s.contact[0] ? Side::Right : Side::Left;
      worst_single = std::max(worst_single, std::abs(leg_chain(w, s, st) - s.com_height_m));
      ++single;
    } else if (s.contact[0] && s.contact[1]) {
      const double blend = s.load_share[0] * leg_chain(w, s, Side::Right) + s.load_share[1] * leg_chain(w, s, Side::Left);
      worst_double = std::max(worst_double, std::abs(blend - s.com_height_m));
      EXPECT_NEAR(s.load_share[0] + s.load_share[1], 1.0, 1e-12);
      ++dbl;
    }
  }
  EXPECT_GT(single, 1000);
  EXPECT_GT(dbl, 200);
  EXPECT_LT(worst_single, 1e-9);
  EXPECT_LT(worst_double, 1e-9);
}

// Peak-to-peak CoM excursion per stride and the number of CoM maxima per stride.
void com_excursion(double speed, double& excursion, double& peaks_per_stride) {
  WalkerConfig c;
  c.speed_mps = speed;
  c.variability = 0;
  const auto r = run(c, 5, 40.0);
  const auto hs = testing::event_times(r, GaitEvent::Kind::HeelStrike, Side::Right);
  std::vector<double> ex;
  int peaks = 0, strides = 0;
  for (size_t k = 2; k + 1 < hs.size(); ++k) {
    double lo = 1e9, hi = -1e9;
    for (size_t i = 1; i + 1 < r.samples.size(); ++i) {
      const double t = r.samples[i].t_s;
      if (t < hs[k] || t >= hs[k + 1]) continue;
      const double h = r.samples[i].com_height_m;
      lo = std::min(lo, h);
      hi = std::max(hi, h);
      // A CoM maximum: the highest point within +-15 % of the stride around it.
      const auto w = static_cast<size_t>(0.15 * (hs[k + 1] - hs[k]) * c.rate_hz);
      bool top = i >= w && i + w < r.samples.size();
      for (size_t j = i - std::min(i, w); top && j <= i + w; ++j)
        top = j == i || r.samples[j].com_height_m < h;
      if (top) ++peaks;
    }
    ex.push_back(hi - lo);
    ++strides;
  }
  excursion = testing::mean(ex);
  peaks_per_stride = static_cast<double>(peaks) / strides;
}

TEST(VirtualWalker, ComExcursionIsRealisticAndGrowsWithSpeed) {
  double slow, fast, p_slow, p_fast, mid, p_mid;
  com_excursion(0.8, slow, p_slow);
  com_excursion(1.2, mid, p_mid);
  com_excursion(1.6, fast, p_fast);
  // Published vertical pelvis excursion in normal walking: a few centimetres.
  EXPECT_GT(slow, 0.015);
  EXPECT_GT(mid, 0.02);
  EXPECT_LT(mid, 0.05);
  EXPECT_LT(fast, 0.05);
  EXPECT_LT(slow, mid);
  EXPECT_LT(mid, fast);
  EXPECT_DOUBLE_EQ(p_slow, 2.0);  // one maximum per single support
  EXPECT_DOUBLE_EQ(p_mid, 2.0);
  EXPECT_DOUBLE_EQ(p_fast, 2.0);
}

TEST(VirtualWalker, StandsStillThenStartsSmoothly) {
  WalkerConfig c;
  c.stand_s = 2.0;
  c.standing.offset.knee[0].flexion = rad(5);
  c.standing.offset.hip[1].rotation = rad(-8);  // left thigh externally rotated
  VirtualWalker w(c, 9);
  const double bw = c.body.mass_kg * 9.81;
  Eigen::Quaterniond q0;
  for (int i = 0; i < 200; ++i) {
    const WalkerSample& s = w.step();
    EXPECT_NEAR(s.t_s, i * 0.01, 1e-12);
    EXPECT_FALSE(s.walking);
    EXPECT_EQ(s.n_events, 0);
    EXPECT_TRUE(s.contact[0] && s.contact[1]);
    EXPECT_NEAR(s.angles.knee[0].flexion, rad(5), 1e-15);
    EXPECT_NEAR(s.angles.hip[1].rotation, rad(-8), 1e-15);
    EXPECT_NEAR(s.heel_load_n[0] + s.heel_load_n[1] + s.forefoot_load_n[0] + s.forefoot_load_n[1], bw, 1e-6);
    if (i == 0) q0 = s.q_wb[index(Segment::ShankR)];
    EXPECT_EQ(s.q_wb[index(Segment::ShankR)].coeffs(), q0.coeffs());
  }
  // After the start-up stride the offsets are gone: angles equal a neutral-standing twin's.
  WalkerConfig plain = c;
  plain.standing = StandingPose{};
  VirtualWalker twin(plain, 9);
  for (int i = 0; i < 200; ++i) twin.step();
  double diff_late = 0;
  for (int i = 200; i < 1000; ++i) {
    const WalkerSample& s = w.step();
    const WalkerSample& t = twin.step();
    if (s.t_s > 2.0 + 1.5 * w.nominal_stride_time_s())
      diff_late = std::max(diff_late, std::abs(s.angles.knee[0].flexion - t.angles.knee[0].flexion));
  }
  EXPECT_EQ(diff_late, 0.0);
}

TEST(VirtualWalker, AnglesAndCoMAreSmooth) {
  for (Profile p : {Profile::Healthy, Profile::Hemiplegic}) {
    WalkerConfig c;
    c.profile = p;
    c.speed_mps = 1.4;
    c.variability = 2.0;
    const auto r = run(c, 21, 40.0);
    // Second differences bound the angular acceleration: a jump in angle or
    // velocity between samples would show up as a huge value here.
    double worst_acc = 0, worst_com_vel = 0;
    for (size_t i = 1; i + 1 < r.samples.size(); ++i) {
      for (Side s : kSides) {
        const auto f = [&](size_t j) { return r.samples[j].angles.knee[index(s)].flexion; };
        const auto h = [&](size_t j) { return r.samples[j].angles.hip[index(s)].flexion; };
        worst_acc = std::max({worst_acc, std::abs(f(i + 1) - 2 * f(i) + f(i - 1)) * 1e4,
                              std::abs(h(i + 1) - 2 * h(i) + h(i - 1)) * 1e4});
      }
      worst_com_vel = std::max(worst_com_vel, std::abs(r.samples[i + 1].com_height_m - r.samples[i].com_height_m) * 100);
    }
    EXPECT_LT(worst_acc, 400.0);  // rad/s^2; swing knee peaks near 200 in normal gait
    if (p == Profile::Healthy) {
      EXPECT_LT(worst_com_vel, 0.6);  // m/s at 1.4 m/s, variability 2 (per-speed bounds: test_walker_com.cpp)
    }
  }
}

TEST(VirtualWalker, LoadsAverageToBodyWeight) {
  WalkerConfig c;
  c.speed_mps = 1.0;
  const auto r = run(c, 4, 40.0);
  double sum = 0;
  int n = 0;
  for (const WalkerSample& s : r.samples) {
    if (s.t_s < 6.0) continue;
    for (int i = 0; i < 2; ++i) {
      EXPECT_GE(s.heel_load_n[i], 0.0);
      EXPECT_GE(s.forefoot_load_n[i], 0.0);
      if (!s.contact[i]) {
        EXPECT_EQ(s.heel_load_n[i] + s.forefoot_load_n[i], 0.0);
      }
    }
    sum += s.heel_load_n[0] + s.heel_load_n[1] + s.forefoot_load_n[0] + s.forefoot_load_n[1];
    ++n;
  }
  // The dynamic part is m * CoM acceleration, which averages out over whole strides.
  EXPECT_NEAR(sum / n / (c.body.mass_kg * 9.81), 1.0, 0.03);
}


// A new belt speed (a protocol's speed schedule): the strides drawn after it
// take that speed's cadence within a few strides, joint angles stay as smooth
// as in steady walking, and the same calls give the same samples.
TEST(VirtualWalker, ChangesSpeedSmoothlyWithinAFewStrides) {
  WalkerConfig cfg;
  cfg.speed_mps = 0.8;
  cfg.variability = 0.0;  // identical strides: the period is the speed's alone
  const double stride_fast = VirtualWalker([&] { WalkerConfig c = cfg; c.speed_mps = 1.2; return c; }(), 1)
                                 .nominal_stride_time_s();
  VirtualWalker w(cfg, 1);
  const double stride_slow = w.nominal_stride_time_s();
  ASSERT_GT(stride_slow - stride_fast, 0.05);  // the change is large enough to see
  std::vector<double> peaks;
  double prev_hip = 0.0, max_step_before = 0.0, max_step_after = 0.0;
  const double t_change = 15.0;
  for (int i = 0; i < 3500; ++i) {  // 35 s at 100 Hz
    const WalkerSample& s = w.step();
    if (i == static_cast<int>(t_change * 100)) w.set_speed(1.2);
    for (int e = 0; e < s.n_events; ++e)
      if (s.events[e].kind == GaitEvent::Kind::HipPeak && s.events[e].side == Side::Right) peaks.push_back(s.events[e].t_s);
    const double hip = s.angles.hip[index(Side::Right)].flexion;
    if (s.t_s > cfg.stand_s + 5.0) {
      double& m = s.t_s < t_change ? max_step_before : max_step_after;
      m = std::max(m, std::abs(hip - prev_hip));
    }
    prev_hip = hip;
  }
  EXPECT_DOUBLE_EQ(w.config().speed_mps, 1.2);
  EXPECT_NEAR(w.nominal_stride_time_s(), stride_fast, 1e-12);
  // Strides before the change at the slow period, and from the fourth stride
  // after it at the fast one (two are drawn ahead, one blends).
  int checked_slow = 0, checked_fast = 0;
  for (size_t k = 1; k < peaks.size(); ++k) {
    const double period = peaks[k] - peaks[k - 1];
    if (peaks[k] < t_change && peaks[k - 1] > cfg.stand_s + 4.0) {
      EXPECT_NEAR(period, stride_slow, 0.01) << "stride ending at " << peaks[k];
      ++checked_slow;
    }
    if (peaks[k - 1] > t_change + 4 * stride_slow) {
      EXPECT_NEAR(period, stride_fast, 0.01) << "stride ending at " << peaks[k];
      ++checked_fast;
    }
  }
  EXPECT_GE(checked_slow, 4);
  EXPECT_GE(checked_fast, 8);
  // Faster walking has larger angle rates; the transition adds no jump of its own.
  EXPECT_LT(max_step_after, 1.6 * max_step_before);
  EXPECT_THROW(w.set_speed(2.5), Error);
  try {
    w.set_speed(0.2);
    ADD_FAILURE() << "no error for 0.2 m/s";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "walker: speed_mps must be within 0.4 .. 1.8 m/s, got 0.200000");
  }
}

}  // namespace
}  // namespace bws::subject
