// IMU simulator: each error term measured against what the error model says.

#include "core/error.hpp"
#include "core/rotation.hpp"
#include "subject/imu_sim.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bws::subject {
namespace {

// True sensor orientation for a sample: q_wb * q_sb_true^-1.
Eigen::Quaterniond truth(const ImuSimulator& sim, const WalkerSample& s, int i) {
  return s.q_wb[i] * sim.true_mounting().sensor[i].q_sb.conjugate();
}

TEST(ImuSimulator, RejectsBadErrorModel) {
  ImuErrorModel e;
  e.dropout_prob = 1.5;
  try {
    ImuSimulator sim(MountingConfig::paper_default(), e, 1);
    FAIL();
  } catch (const Error& err) {
    EXPECT_STREQ(err.what(), "ImuErrorModel.dropout_prob = 1.5 is outside 0 .. 1");
  }
}

TEST(ImuSimulator, ErrorFreeSensorsReportTheSegmentsThroughTheMounting) {
  VirtualWalker w(WalkerConfig{}, 1);
  ImuSimulator sim(MountingConfig::paper_default(), ImuErrorModel{}, 2);
  for (int n = 0; n < 800; ++n) {
    const WalkerSample& s = w.step();
    const auto& o = sim.measure(s);
    for (int i = 0; i < kNumSegments; ++i) {
      ASSERT_TRUE(o.frame.valid[i]);
      // q_WB = q_WS * q_SB (core/mounting.hpp).
      EXPECT_LT(angle_between(o.frame.q_ws[i] * MountingConfig::paper_default().sensor[i].q_sb, s.q_wb[i]), 1e-12);
      EXPECT_EQ(o.device_time_s[i], s.t_s);
    }
  }
}

TEST(ImuSimulator, NoiseMisalignmentAndDriftHaveTheStatedSize) {
  const MountingConfig nominal = MountingConfig::paper_default();
  {
    ImuErrorModel e;
    e.misalignment_deg = 5.0;
    ImuSimulator sim(nominal, e, 7);
    for (int i = 0; i < kNumSegments; ++i)
      EXPECT_NEAR(deg(angle_between(sim.true_mounting().sensor[i].q_sb, nominal.sensor[i].q_sb)), 5.0, 1e-9);
  }
  {
    ImuErrorModel e;
    e.white_noise_deg_rms = 0.5;
    ImuSimulator sim(nominal, e, 7);
    VirtualWalker w(WalkerConfig{}, 3);
    double sum_sq = 0;
    int n = 0;
    for (int k = 0; k < 6000; ++k) {
      const WalkerSample& s = w.step();
      const auto& o = sim.measure(s);
      for (int i = 0; i < kNumSegments; ++i, ++n) sum_sq += std::pow(deg(angle_between(o.frame.q_ws[i], truth(sim, s, i))), 2);
    }
    // 30000 draws: the RMS is within a few per mille of 0.5 deg.
    EXPECT_NEAR(std::sqrt(sum_sq / n), 0.5, 0.01);
  }
  {
    ImuErrorModel e;
    e.drift_deg_per_min = 0.5;
    ImuSimulator sim(nominal, e, 7);
    WalkerConfig c;
    c.stand_s = 1.0;
    VirtualWalker w(c, 3);
    for (int k = 0; k < 12000; ++k) {
      const WalkerSample& s = w.step();
      const auto& o = sim.measure(s);
      if (k % 1000 != 999) continue;
      for (int i = 0; i < kNumSegments; ++i) {
        EXPECT_NEAR(deg(angle_between(o.frame.q_ws[i], truth(sim, s, i))), 0.5 * s.t_s / 60.0, 1e-9);
        // Drift is a rotation about a fixed world axis.
        const Eigen::AngleAxisd d(o.frame.q_ws[i] * truth(sim, s, i).conjugate());
        EXPECT_GT(std::abs(d.axis().dot(sim.drift_axis(static_cast<Segment>(i)))), 1.0 - 1e-9);
      }
    }
  }
}

TEST(ImuSimulator, DropoutsDuplicatesAndJitter) {
  ImuErrorModel e;
  e.dropout_prob = 0.02;
  e.duplicate_prob = 0.01;
  e.timestamp_jitter_ms = 2.0;
  ImuSimulator sim(MountingConfig::paper_default(), e, 5);
  VirtualWalker w(WalkerConfig{}, 6);
  int drops = 0, dups = 0, n = 0;
  double jitter_sq = 0;
  int jn = 0;
  std::array<Eigen::Quaterniond, kNumSegments> last_q;
  std::array<double, kNumSegments> last_t{};
  for (int k = 0; k < 20000; ++k) {
    const WalkerSample& s = w.step();
    const auto o = sim.measure(s);
    for (int i = 0; i < kNumSegments; ++i, ++n) {
      if (!o.frame.valid[i]) {
        ++drops;
      } else if (k > 0 && o.device_time_s[i] == last_t[i]) {
        ++dups;
        EXPECT_EQ(o.frame.q_ws[i].coeffs(), last_q[i].coeffs());
      } else {
        jitter_sq += std::pow(o.device_time_s[i] - s.t_s, 2);
        ++jn;
      }
      last_q[i] = o.frame.q_ws[i];
      last_t[i] = o.device_time_s[i];
    }
  }
  // Binomial counts within 5 standard deviations; jitter sd within 3 %.
  EXPECT_NEAR(drops, 0.02 * n, 5 * std::sqrt(0.02 * n));
  EXPECT_NEAR(dups, 0.01 * 0.98 * n, 5 * std::sqrt(0.01 * n));
  EXPECT_NEAR(std::sqrt(jitter_sq / jn) * 1e3, 2.0, 0.06);
}

TEST(ImuSimulator, SameSeedSameBytes) {
  ImuErrorModel e;
  e.white_noise_deg_rms = 0.5;
  e.misalignment_deg = 5;
  e.drift_deg_per_min = 0.5;
  e.dropout_prob = 0.01;
  e.timestamp_jitter_ms = 1;
  VirtualWalker w(WalkerConfig{}, 1);
  ImuSimulator a(MountingConfig::paper_default(), e, 9), b(MountingConfig::paper_default(), e, 9),
      c(MountingConfig::paper_default(), e, 10);
  bool same = true, differs = false;
  for (int k = 0; k < 1000; ++k) {
    const WalkerSample& s = w.step();
    const auto oa = a.measure(s);
    const auto& ob = b.measure(s);
    const auto& oc = c.measure(s);
    for (int i = 0; i < kNumSegments; ++i) {
      same = same && oa.frame.q_ws[i].coeffs() == ob.frame.q_ws[i].coeffs() && oa.device_time_s[i] == ob.device_time_s[i];
      differs = differs || oa.frame.q_ws[i].coeffs() != oc.frame.q_ws[i].coeffs();
    }
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace bws::subject
