// A gaittoolbox trial (Vicon segment orientations and the pelvis point) as a
// dataset: angles from the segment orientations, PELV_3 as the reference,
// body dimensions and speed estimated from the trial itself.
#include "datasets/gaittoolbox_writer.hpp"
#include "datasets/recorded.hpp"
#include "kinematics/readers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace bws::datasets {
namespace {

TEST(Gaittoolbox, AWalkerTrialGivesPairsWithItsBodyAndSpeedEstimated) {
  const std::string dir = ::testing::TempDir() + "bws_gtb_walk";
  std::filesystem::remove_all(dir);
  subject::WalkerConfig cfg;
  cfg.stand_s = 1.0;
  cfg.speed_mps = 1.0;
  cfg.body.height_m = 1.74;
  bws::test::write_gaittoolbox_walk(dir, "W-1", cfg, 5, 2000);
  const kinematics::GaittoolboxTrial trial = kinematics::find_gaittoolbox_trial(dir);
  EXPECT_EQ(trial.name, "W-1");
  for (Side side : kSides) {
    GaittoolboxInfo info;
    const estimation::Dataset d = dataset_from_gaittoolbox(trial, side, 4, &info);
    ASSERT_GE(d.pairs.size(), 10u) << side_letter(side);
    // Leg length: the side's hip-joint-centre height at mid-stance, a little
    // below the standing height (the knee keeps some flexion).
    const double leg = cfg.body.height_m * cfg.body.leg_ratio;
    EXPECT_LT(info.leg_length_m, leg + 1e-3);
    EXPECT_GT(info.leg_length_m, 0.97 * leg);
    EXPECT_NEAR(info.height_m, info.leg_length_m / 0.530, 1e-9);
    EXPECT_NEAR(info.mean_speed_mps, cfg.speed_mps, 0.01);
    EXPECT_NEAR(info.pelv_above_hjc_m, bws::test::kPelvAboveHjcM, 0.005);
    for (const auto& p : d.pairs) {
      EXPECT_EQ(p.subject, 4);
      EXPECT_EQ(p.side, side == Side::Right ? 0 : 1);
      EXPECT_NEAR(p.height_m, info.height_m, 1e-5);  // stored as float
    }
    // The reference is PELV_3, the walker's CoM + 0.094 m, normalised by the estimated height.
    const double mean_next = [&] {
      double s = 0;
      for (float v : d.pairs[3].com_next) s += v;
      return s / static_cast<double>(d.pairs[3].com_next.size());
    }();
    EXPECT_NEAR(mean_next * info.height_m, 0.53 * cfg.body.height_m + bws::test::kPelvAboveHjcM, 0.03);
  }
}

}  // namespace
}  // namespace bws::datasets
