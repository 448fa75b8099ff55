// The support-to-CoM coupling (docs/plant.md): constant BWS shifts the pelvis up
// about statically and keeps the walker's excursion; position-controlled support
// (VCHA) makes the harness force follow the lift-to-pelvis mismatch and pulls
// the CoM excursion toward the lift path. Both lift laws are driven directly here.
#include "hardware/sim/plant.hpp"
#include "subject/walker.hpp"
#include "walker_drive.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace bws::sim {
namespace {

constexpr double kSupportN = 300.0;
constexpr double kStandS = 3.0, kTotalS = 11.0, kSettledS = 5.0;  // walking from 3 s; statistics after 5 s

struct Stats {
  double force_mean, force_sd, pelvis_p2p, walker_p2p, shift_m, rms_pelvis_vs_walker;
};

Stats stats(const test::WalkTrace& tr) {
  std::vector<size_t> idx;
  for (size_t i = 0; i < tr.t.size(); ++i) if (tr.t[i] >= kSettledS) idx.push_back(i);
  double fm = 0, sh = 0;
  for (size_t i : idx) { fm += tr.force[i]; sh += tr.pelvis[i] - tr.walker[i]; }
  fm /= idx.size(); sh /= idx.size();
  double fv = 0, rms = 0, pmin = 1e9, pmax = -1e9, wmin = 1e9, wmax = -1e9;
  for (size_t i : idx) {
    fv += (tr.force[i] - fm) * (tr.force[i] - fm);
    const double d = tr.pelvis[i] - tr.walker[i] - sh;
    rms += d * d;
    pmin = std::min(pmin, tr.pelvis[i]); pmax = std::max(pmax, tr.pelvis[i]);
    wmin = std::min(wmin, tr.walker[i]); wmax = std::max(wmax, tr.walker[i]);
  }
  return Stats{fm, std::sqrt(fv / idx.size()), pmax - pmin, wmax - wmin, sh, std::sqrt(rms / idx.size())};
}

struct WalkSetup {
  PlantParameters params = PlantParameters::reference();
  subject::WalkerConfig wc;
  double h0 = 0, z0 = 0;
  WalkSetup() {
    wc.stand_s = kStandS;
    subject::VirtualWalker probe(wc, 7);
    h0 = probe.step().com_height_m;
    params.body.standing_com_height_m = h0;
    const double k = params.harness.stiffness_n_per_m, kl = params.body.leg_stiffness_n_per_m;
    z0 = h0 + params.harness.rest_length_m + kSupportN * (k + kl) / (k * kl);
  }
};

test::WalkTrace run_constant_force(const WalkSetup& s, double gain_mps_per_n) {
  Plant plant(s.params, DeviceConfig{}, s.z0);
  subject::VirtualWalker walker(s.wc, 7);
  plant.lift().set_enabled(true);
  double u = s.z0;
  return test::walk(plant, walker, kTotalS, [&](Plant& p, double, double) {
    // Admittance force loop: move the lift at a speed proportional to the force error.
    const double v = gain_mps_per_n * (kSupportN - p.load_cell().latest().force_n);
    u += v * 1e-3;
    p.lift().set_target(u, v);
  });
}

test::WalkTrace run_vcha(const WalkSetup& s) {
  Plant plant(s.params, DeviceConfig{}, s.z0);
  subject::VirtualWalker walker(s.wc, 7);
  plant.lift().set_enabled(true);
  const double offset = s.z0 - s.h0;
  return test::walk(plant, walker, kTotalS, [&](Plant& p, double h, double hdot) { p.lift().set_target(h + offset, hdot); });
}

test::WalkTrace run_position_hold(const WalkSetup& s) {
  Plant plant(s.params, DeviceConfig{}, s.z0);
  subject::VirtualWalker walker(s.wc, 7);
  plant.lift().set_enabled(true);
  return test::walk(plant, walker, kTotalS, [&](Plant& p, double, double) { p.lift().set_target(s.z0, 0.0); });
}

TEST(Coupling, ConstantForceAndVchaDifferInForceVariationAndExcursion) {
  const WalkSetup s;
  const Stats cf = stats(run_constant_force(s, 0.004));
  const test::WalkTrace vcha = run_vcha(s);
  const Stats vc = stats(vcha);
  const Stats ph = stats(run_position_hold(s));
  const double walker_p2p = cf.walker_p2p;
  ASSERT_GT(walker_p2p, 0.02);  // the walker's CoM excursion at 1 m/s: a few cm

  // Constant BWS: the support force holds, the pelvis rides about statically
  // F / k_leg above the walker's path and keeps its excursion.
  EXPECT_NEAR(cf.force_mean, kSupportN, 5.0);
  EXPECT_NEAR(cf.shift_m, kSupportN / s.params.body.leg_stiffness_n_per_m, 0.15 * kSupportN / s.params.body.leg_stiffness_n_per_m);
  EXPECT_GT(cf.pelvis_p2p, 0.85 * walker_p2p);
  EXPECT_LT(cf.pelvis_p2p, 1.05 * walker_p2p);

  // VCHA: the lift follows the walker's path, so the pelvis follows the lift path
  // (to 0.3 mm rms) and the force varies only with the tracking mismatch.
  EXPECT_LT(vc.rms_pelvis_vs_walker, 0.3e-3);
  EXPECT_NEAR(vc.pelvis_p2p, walker_p2p, 0.02 * walker_p2p);
  // Its tracking error stays far inside the drive's following-error window.
  double track = 0.0;
  for (size_t i = 0; i < vcha.t.size(); ++i) {
    if (vcha.t[i] >= kSettledS) track = std::max(track, std::fabs(vcha.lift[i] - vcha.walker[i] - (s.z0 - s.h0)));
  }
  std::printf("VCHA max tracking error %.2f mm\n", track * 1e3);
  EXPECT_LT(track, 0.25 * s.params.lift.following_error_max_m);

  // The two differ measurably in force variation and in CoM excursion.
  EXPECT_LT(vc.force_sd, 0.75 * cf.force_sd);
  EXPECT_GT(std::fabs(cf.pelvis_p2p - vc.pelvis_p2p), 1e-3);
  EXPECT_GT(cf.rms_pelvis_vs_walker, 3.0 * vc.rms_pelvis_vs_walker);

  // A lift path that ignores the walker (position hold) pulls the excursion
  // toward its flat path, and the force follows the mismatch.
  EXPECT_LT(ph.pelvis_p2p, 0.85 * walker_p2p);
  EXPECT_GT(ph.force_sd, 2.0 * cf.force_sd);
}

}  // namespace
}  // namespace bws::sim
