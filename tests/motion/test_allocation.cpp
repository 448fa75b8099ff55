// Zero heap allocations per control tick on the lift path (trajectory sample,
// controller, envelope, lift_command_t), and when a prediction is pushed or
// the height offset changes; checked with a counting global operator new.
#include "motion/bws_controller.hpp"
#include "prediction_fixture.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

namespace {
std::atomic<long> g_allocations{0};
}

// Matched malloc/free replacements; see tests/kinematics/test_allocation.cpp
// for why the GCC mismatched-new-delete warning is silenced here.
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

namespace bws::motion {
namespace {

TEST(Allocation, LiftTickAllocatesNothing) {
  const DeviceConfig cfg;
  const double dt = 0.001;
  SafetyEnvelope env(cfg, dt);
  BwsController ctl(ControllerGains{}, cfg.lift, dt);
  LiftTrajectory traj(trajectory_config(cfg, 10000.0));
  const auto first = test::make_prediction(0, 1.1);
  const auto second = test::make_prediction(1, 1.0, 1.75, 0.56);
  env.reset(MotionState{1.45, 0.0, 0.0});
  ctl.reset(MotionState{1.45, 0.0, 0.0}, 0.3);
  lift_command_t msg{};
  double sum = 0.0;

  const long before = g_allocations.load();
  traj.push(first, 0.0);
  const LiftMode modes[] = {LiftMode::ConstantForce, LiftMode::Blend, LiftMode::Vcha, LiftMode::Hold,
                            LiftMode::Planned, LiftMode::QuickStop, LiftMode::Idle};
  ctl.set_beta(0.5);
  for (int k = 0; k < 14000; ++k) {
    const double t = (k + 1) * dt;
    if (k % 2000 == 0) ctl.set_mode(modes[k / 2000]);
    if (k == 1100) traj.push(second, 1.1);
    if (k == 5000) traj.set_height_offset(0.03);
    ControllerInput in;
    in.t_s = t;
    in.force_n = 200.0 + (k % 7);
    in.force_valid = true;
    in.vcha = traj.sample(t);
    in.planned = LiftRequest{1.4, 0.0, 0.0};
    in.planned_valid = true;
    const auto out = ctl.update(in);
    const auto res = env.lift(out.desired, in.force_n, true, true);
    ctl.commit(res);
    ctl.fill(msg, static_cast<int64_t>(t * 1e6), out, res);
    sum += env.treadmill(1.0).speed_mps + msg.position_m;
  }
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0);
  EXPECT_GT(sum, 0.0);
  // The counter works: a vector allocation is seen.
  auto v = std::make_unique<std::vector<int>>(10);
  EXPECT_GT(g_allocations.load(), after);
}

}  // namespace
}  // namespace bws::motion
