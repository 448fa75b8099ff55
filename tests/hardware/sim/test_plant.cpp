// The plant's lift, harness and time handling against the model in docs/plant.md.
#include "core/error.hpp"
#include "hardware/sim/plant.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace bws::sim {
namespace {

using ::testing::HasSubstr;

constexpr double kZ0 = 1.45;

Plant make_plant(const PlantParameters& p = PlantParameters::reference()) { return Plant(p, DeviceConfig{}, kZ0); }

TEST(Plant, StartsInStaticEquilibriumAndTheBrakeHolds) {
  Plant plant = make_plant();
  const PlantParameters& p = plant.parameters();
  const double f0 = plant.harness_force_n();
  const double k = p.harness.stiffness_n_per_m, kl = p.body.leg_stiffness_n_per_m;
  EXPECT_NEAR(f0, k * (kZ0 - p.body.standing_com_height_m - p.harness.rest_length_m) / (1.0 + k / kl), 1e-9);
  for (int i = 0; i < 1000; ++i) plant.step(1e-3);  // brake on, power stage off
  EXPECT_EQ(plant.lift().true_position_m(), kZ0);
  EXPECT_NEAR(plant.harness_force_n(), f0, 1e-6);
}

TEST(Plant, EnablingDoesNotLetThePatientSag) {
  Plant plant = make_plant();
  plant.lift().set_enabled(true);
  for (int i = 0; i < 2000; ++i) {
    plant.lift().set_target(kZ0, 0.0);
    plant.step(1e-3);
  }
  EXPECT_NEAR(plant.lift().true_position_m(), kZ0, 5e-5);
}

TEST(Plant, SlicingTimeDifferentlyGivesTheSameTrajectory) {
  // One plant stepped in 1 ms slices, another in 0.25 + 0.75 ms slices: the
  // fixed sub-step grid makes them identical at every 1 ms boundary.
  Plant a = make_plant(), b = make_plant();
  a.lift().set_enabled(true);
  b.lift().set_enabled(true);
  for (int i = 0; i < 500; ++i) {
    const double u = kZ0 + 0.01 * std::sin(2.0 * 3.14159 * 2.0 * i * 1e-3);
    a.lift().set_target(u, 0.0);
    b.lift().set_target(u, 0.0);
    a.step(1e-3);
    b.step(0.25e-3);
    b.step(0.75e-3);
    ASSERT_EQ(a.t_ns(), b.t_ns());
    ASSERT_EQ(a.lift().true_position_m(), b.lift().true_position_m());
    ASSERT_EQ(a.harness_force_n(), b.harness_force_n());
  }
  // A slice shorter than a sub-step is carried over, not lost.
  Plant c = make_plant();
  for (int i = 0; i < 20; ++i) c.step(0.05e-3);
  EXPECT_EQ(c.t_ns(), 1000000);
}

TEST(Plant, TargetsTakeEffectAfterTheTransportDelay) {
  // Targets at 1 kHz; the drive interpolates linearly between consecutive
  // targets, each reaching the servo transport_delay_s after it arrived.
  const PlantParameters p = PlantParameters::reference();
  Plant plant = make_plant(p);
  plant.lift().set_enabled(true);
  for (int i = 0; i < 100; ++i) {
    plant.lift().set_target(kZ0, 0.0);
    plant.step(1e-3);
  }
  const int64_t t_step = plant.t_ns();
  const auto delay_ns = static_cast<int64_t>(std::llround(p.lift.transport_delay_s * 1e9));
  double at_prev = 0, at_mid = 0, at_full = 0;
  for (int i = 0; i < 100; ++i) {
    if (i % 10 == 0) plant.lift().set_target(kZ0 + 0.005, 0.0);
    plant.step(1e-4);
    const int64_t since = plant.t_ns() - t_step;
    if (since == delay_ns - 1000000) at_prev = plant.lift().demanded_position_m();
    if (since == delay_ns - 500000) at_mid = plant.lift().demanded_position_m();
    if (since == delay_ns) at_full = plant.lift().demanded_position_m();
  }
  EXPECT_NEAR(at_prev, kZ0, 1e-12);            // the previous target still in effect
  EXPECT_NEAR(at_mid, kZ0 + 0.0025, 1e-12);    // half way between the two
  EXPECT_NEAR(at_full, kZ0 + 0.005, 1e-12);    // the new target, delay after it arrived
}

TEST(Plant, ServoTracksAStepAtItsBandwidth) {
  Plant plant = make_plant();
  plant.lift().set_enabled(true);
  for (int i = 0; i < 300; ++i) {
    plant.lift().set_target(kZ0 + 0.005, 0.0);
    plant.step(1e-3);
  }
  // 15 Hz, zeta 0.8 (+ delay): settled within 1 % of the step after 0.3 s.
  EXPECT_NEAR(plant.lift().true_position_m(), kZ0 + 0.005, 5e-5);
  // The encoder reports multiples of its resolution.
  const double q = plant.parameters().lift.encoder_resolution_m;
  const double counts = plant.lift().position_m() / q;
  EXPECT_NEAR(counts, std::round(counts), 1e-6);
  EXPECT_LE(std::fabs(plant.lift().position_m() - plant.lift().true_position_m()), 0.5 * q + 1e-12);
}

TEST(Plant, FollowingErrorFaultsAndTheBrakeHoldsThePatient) {
  Plant plant = make_plant();
  plant.lift().set_enabled(true);
  plant.lift().set_target(kZ0 + 0.05, 0.0);  // 5 cm jump: beyond the 2 cm following-error window
  for (int i = 0; i < 20; ++i) plant.step(1e-3);
  EXPECT_EQ(plant.lift().fault_code(), kFaultFollowingError);
  EXPECT_FALSE(plant.lift().enabled());
  const double held = plant.lift().true_position_m();
  for (int i = 0; i < 500; ++i) plant.step(1e-3);
  EXPECT_EQ(plant.lift().true_position_m(), held);
  EXPECT_GT(plant.harness_force_n(), 100.0);  // still carrying the patient
  plant.lift().set_enabled(true);             // refused while faulted
  EXPECT_FALSE(plant.lift().enabled());
  plant.lift().clear_fault();                 // the cause (power stage off) is gone
  EXPECT_EQ(plant.lift().fault_code(), 0);
  plant.lift().set_enabled(true);
  EXPECT_TRUE(plant.lift().enabled());
}

TEST(Plant, SustainedPeakForceFaultsOverCurrent) {
  // A motor too weak for the patient's load: the servo asks for more than the
  // peak force for as long as it holds the patient.
  PlantParameters p = PlantParameters::reference();
  p.lift.rated_force_n = 200.0;
  p.lift.peak_force_ratio = 1.0;
  Plant plant = make_plant(p);
  ASSERT_GT(plant.harness_force_n(), 250.0);
  plant.lift().set_enabled(true);
  int i = 0;
  for (; i < 200 && plant.lift().fault_code() == 0; ++i) {
    plant.lift().set_target(kZ0, 0.0);
    plant.step(1e-3);
  }
  EXPECT_EQ(plant.lift().fault_code(), kFaultOverCurrent);
  const double over_current_ms = plant.parameters().lift.over_current_s * 1e3;
  EXPECT_GE(i, static_cast<int>(over_current_ms));
  EXPECT_LE(i, static_cast<int>(over_current_ms) + 10);
}

TEST(Plant, InjectedFaultBlocksClearingUntilWithdrawn) {
  Plant plant = make_plant();
  plant.lift().set_enabled(true);
  plant.lift().inject_fault(0x5530);
  EXPECT_EQ(plant.lift().fault_code(), 0x5530);
  EXPECT_FALSE(plant.lift().enabled());
  plant.lift().clear_fault();
  EXPECT_EQ(plant.lift().fault_code(), 0x5530);
  plant.lift().inject_fault(0);
  plant.lift().clear_fault();
  EXPECT_EQ(plant.lift().fault_code(), 0);
}

TEST(Plant, HarnessGoesSlackWhenTheLiftDropsBelowRestLength) {
  const PlantParameters p = PlantParameters::reference();
  const double slack_height = p.body.standing_com_height_m + p.harness.rest_length_m - 0.01;
  Plant plant(p, DeviceConfig{}, slack_height);
  EXPECT_EQ(plant.harness_force_n(), 0.0);
  EXPECT_EQ(plant.truth().pelvis_height_m, p.body.standing_com_height_m);
}

TEST(Plant, PelvisFollowsTheInterpolatedWalkerPath) {
  const PlantParameters p = PlantParameters::reference();
  Plant plant(p, DeviceConfig{}, 1.0);  // slack harness: the pelvis is the walker path
  plant.push_walker_sample(0.00, 0.95);
  plant.push_walker_sample(0.01, 0.96);
  for (int i = 0; i < 5; ++i) plant.step(1e-3);
  EXPECT_NEAR(plant.truth().walker_height_m, 0.955, 1e-12);
  EXPECT_NEAR(plant.truth().pelvis_height_m, 0.955, 1e-12);
  EXPECT_NEAR(plant.truth().pelvis_velocity_mps, 1.0, 1e-9);
  for (int i = 0; i < 10; ++i) plant.step(1e-3);  // beyond the newest sample: hold
  EXPECT_NEAR(plant.truth().walker_height_m, 0.96, 1e-12);
}

TEST(Plant, BadInputIsRefusedWithTheValue) {
  PlantParameters p = PlantParameters::reference();
  p.body.mass_kg = 130.0;
  try {
    Plant bad(p, DeviceConfig{}, kZ0);
    FAIL() << "mass 130 kg accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("body.mass_kg (130) must be in [50, 120]"));
  }
  Plant plant = make_plant();
  try {
    plant.step(2e-3);
    FAIL() << "dt 2 ms accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("step dt (0.002 s) must be in (0, 0.001]"));
  }
  plant.push_walker_sample(0.1, 0.95);
  try {
    plant.push_walker_sample(0.05, 0.95);
    FAIL() << "time going backwards accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("walker sample (t 0.05 s"));
  }
  DeviceConfig dc;
  dc.load_cell.counts_per_n = -1.0;
  EXPECT_THROW(Plant(PlantParameters::reference(), dc, kZ0), Error);
}

}  // namespace
}  // namespace bws::sim
