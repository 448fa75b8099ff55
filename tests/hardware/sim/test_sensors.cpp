// The simulated load cell and treadmill belt.
#include "bws/harness_force_t.hpp"
#include "hardware/sim/belt_axis.hpp"
#include "hardware/sim/load_cell_sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace bws::sim {
namespace {

LoadCellSensor make_cell(const LoadCellConfig& range = {}, double offset = 0.0) {
  LoadCellParameters p;
  p.offset_n = offset;
  return LoadCellSensor(p, range, Rng(42));
}

TEST(LoadCell, NoiseOffsetAndCountsMatchTheParameters) {
  LoadCellSensor cell = make_cell({}, 3.0);
  const double truth = 300.0;
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    cell.sample(i * 1000000LL, truth);
    const LoadCellSample& s = cell.latest();
    ASSERT_EQ(s.status, 0);
    ASSERT_DOUBLE_EQ(s.force_n, s.raw_counts / 20.0);  // counts_per_n = 20
    sum += s.force_n;
    sum2 += s.force_n * s.force_n;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, truth + 3.0, 0.1);   // 5 sigma of the mean is 0.07 N
  EXPECT_NEAR(sd, 2.0, 0.05);            // sigma 2 N (quantum 0.05 N adds ~0.0001 N^2)
  EXPECT_EQ(cell.latest().sequence, static_cast<uint64_t>(n));
}

TEST(LoadCell, SameSeedSameReadings) {
  LoadCellSensor a = make_cell(), b = make_cell();
  for (int i = 0; i < 100; ++i) {
    a.sample(i, 100.0);
    b.sample(i, 100.0);
    ASSERT_EQ(a.latest().raw_counts, b.latest().raw_counts);
  }
}

TEST(LoadCell, ClipsToTheRangeWithStatusBits) {
  LoadCellConfig range;
  range.range_min_n = -50.0;
  range.range_max_n = 400.0;
  LoadCellSensor cell = make_cell(range);
  cell.sample(0, 500.0);
  EXPECT_EQ(cell.latest().status, harness_force_t::STATUS_OVER_RANGE);
  EXPECT_EQ(cell.latest().raw_counts, 8000);
  EXPECT_DOUBLE_EQ(cell.latest().force_n, 400.0);
  cell.sample(1, -100.0);
  EXPECT_EQ(cell.latest().status, harness_force_t::STATUS_UNDER_RANGE);
  EXPECT_DOUBLE_EQ(cell.latest().force_n, -50.0);
}

TEST(LoadCell, FaultSwitches) {
  LoadCellSensor cell = make_cell();
  cell.sample(0, 200.0);
  const LoadCellSample before = cell.latest();
  cell.faults().stuck = true;
  for (int i = 1; i < 50; ++i) cell.sample(i, 200.0 + i);
  EXPECT_EQ(cell.latest().raw_counts, before.raw_counts);  // frozen while readings keep coming
  EXPECT_EQ(cell.latest().sequence, before.sequence + 49);
  cell.faults().stuck = false;
  cell.faults().stale = true;
  const uint64_t seq = cell.latest().sequence;
  cell.sample(100, 250.0);
  EXPECT_EQ(cell.latest().sequence, seq);  // no new reading
  cell.faults().stale = false;
  cell.faults().nan = true;
  cell.sample(101, 250.0);
  EXPECT_TRUE(std::isnan(cell.latest().force_n));
  EXPECT_EQ(cell.latest().status, harness_force_t::STATUS_NAN);
  cell.faults().nan = false;
  cell.faults().over_range = true;
  cell.sample(102, 250.0);
  EXPECT_EQ(cell.latest().status, harness_force_t::STATUS_OVER_RANGE);
  cell.faults().over_range = false;
  cell.sample(103, 250.0);
  EXPECT_EQ(cell.latest().status, 0);
  EXPECT_NEAR(cell.latest().force_n, 250.0, 10.0);
}

TEST(Belt, FirstOrderResponseWithinTheAccelerationLimit) {
  BeltParameters p;
  BeltAxis belt(p);
  belt.set_enabled(true);
  belt.set_target_velocity(1.0);
  double prev = 0.0, max_accel = 0.0;
  const double h = 1e-4;
  for (int i = 0; i < 40000; ++i) {  // 4 s
    belt.substep(h);
    max_accel = std::max(max_accel, (belt.velocity_mps() - prev) / h);
    prev = belt.velocity_mps();
  }
  EXPECT_LE(max_accel, p.accel_max_mps2 + 1e-9);
  EXPECT_NEAR(max_accel, p.accel_max_mps2, 1e-6);  // a 1 m/s step starts at the limit
  EXPECT_NEAR(belt.velocity_mps(), 1.0, 1e-6);
  // Small steps are first order: after one time constant 63 % of the step.
  belt.set_target_velocity(1.05);
  const int tau_steps = static_cast<int>(std::lround(p.time_constant_s / h));
  for (int i = 0; i < tau_steps; ++i) belt.substep(h);
  EXPECT_NEAR(belt.velocity_mps() - 1.0, 0.05 * (1.0 - std::exp(-1.0)), 2e-4);
}

TEST(Belt, OverSpeedFaultsAndBrakesToAStop) {
  BeltParameters p;
  BeltAxis belt(p);
  belt.set_enabled(true);
  belt.set_target_velocity(1.0);
  for (int i = 0; i < 40000; ++i) belt.substep(1e-4);
  belt.set_target_velocity(p.speed_max_mps + 0.1);
  EXPECT_EQ(belt.fault_code(), kFaultBeltSpeed);
  EXPECT_FALSE(belt.enabled());
  belt.clear_fault();  // the over-speed target is still the last one: refused
  EXPECT_EQ(belt.fault_code(), kFaultBeltSpeed);
  for (int i = 0; i < 5000; ++i) belt.substep(1e-4);  // 0.5 s at the deceleration limit
  EXPECT_NEAR(belt.velocity_mps(), 1.0 - 0.5 * p.accel_max_mps2, 1e-6);
  for (int i = 0; i < 20000; ++i) belt.substep(1e-4);
  EXPECT_NEAR(belt.velocity_mps(), 0.0, 1e-5);  // first-order tail below T * a_max
  belt.set_target_velocity(0.5);
  belt.clear_fault();
  EXPECT_EQ(belt.fault_code(), 0);
  belt.inject_fault(0x7500);
  EXPECT_EQ(belt.fault_code(), 0x7500);
  belt.clear_fault();
  EXPECT_EQ(belt.fault_code(), 0x7500);
}

}  // namespace
}  // namespace bws::sim
