// The control-tick path of the simulated devices and the plant allocates
// nothing: read(), write(), quick_stop(), fault_reset(), Plant::step() and
// push_walker_sample(), checked with a counting global operator new.
#include "hardware/sim/sim_lift_drive.hpp"
#include "hardware/sim/sim_load_cell.hpp"
#include "hardware/sim/sim_treadmill_drive.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
}

// Matched malloc/free replacements; see tests/kinematics/test_allocation.cpp
// for why the mismatched-new-delete warning is silenced and the nothrow forms are replaced.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace bws::sim {
namespace {

TEST(Allocation, DeviceReadWriteAndPlantStepAllocateNothing) {
  DeviceConfig config;
  Plant plant(PlantParameters::reference(), config, 1.45);
  SimLiftDrive lift(plant, config);
  SimTreadmillDrive treadmill(plant, config);
  SimLoadCell cell(plant, config);
  lift.configure();
  lift.activate();
  treadmill.configure();
  treadmill.activate();
  cell.configure();
  cell.activate();
  const long before = g_allocations.load();
  double sum = 0.0;
  for (int i = 0; i < 3000; ++i) {
    if (i % 10 == 0) plant.push_walker_sample(i * 1e-3 + 0.01, 0.95 + 0.01 * ((i / 10) % 2));
    const devices::LiftFeedback fb = lift.read();
    const devices::TreadmillFeedback tf = treadmill.read();
    const devices::ForceReading fr = cell.read();
    sum += fb.position_m + tf.speed_mps + fr.force_n;
    lift.write({1.45 + 0.002 * ((i / 200) % 2), 0.0, 0.0});
    treadmill.write(1.0);
    if (i == 1000) lift.link_faults().dropout_reads = 3;
    if (i == 1500) cell.sensor_faults().stuck = true;
    if (i == 2000) lift.quick_stop();
    if (i == 2500) {
      lift.inject_drive_fault(0x2310);
      lift.inject_drive_fault(0);
      lift.fault_reset();
    }
    plant.step(1e-3);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace bws::sim
