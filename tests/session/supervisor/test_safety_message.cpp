// BWS_SAFETY formatting (text, cause, envelope limits), the periodic state
// schedule, and the transition queue between the control and publisher threads.
#include "rig.hpp"
#include "session/supervisor/faults.hpp"
#include "session/supervisor/safety_message.hpp"
#include "core/spsc_ring.hpp"

#include "core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <thread>

namespace bws::supervisor {
namespace {

using ::testing::HasSubstr;

TEST(SafetyMessage, TransitionTextNamesTheSensorAndCarriesTheEnvelope) {
  DeviceConfig c;
  c.lift.speed_max_mps = 0.42;
  c.treadmill.accel_max_mps2 = 0.3;
  Transition t;
  t.t_us = 123'456;
  t.from = SafeState::Normal;
  t.to = SafeState::Degrade;
  t.fault = imu_stale_fault(Segment::ThighL);
  t.detail.age_s = 0.062;
  t.detail.limit_s = 0.050;
  const bws::safety_state_t m = format_transition(t, c);
  EXPECT_EQ(m.text, "IMU thigh_l stale for 62 ms (limit 50 ms)");
  EXPECT_EQ(m.utime, 123'456);
  EXPECT_EQ(m.state, bws::safety_state_t::STATE_DEGRADE);
  EXPECT_EQ(m.previous_state, bws::safety_state_t::STATE_NORMAL);
  EXPECT_EQ(m.cause, bws::safety_state_t::CAUSE_IMU_STALE);
  EXPECT_EQ(m.position_min_m, c.lift.position_min_m);
  EXPECT_EQ(m.position_max_m, c.lift.position_max_m);
  EXPECT_EQ(m.speed_max_mps, 0.42);
  EXPECT_EQ(m.accel_max_mps2, c.lift.accel_max_mps2);
  EXPECT_EQ(m.jerk_max_mps3, c.lift.jerk_max_mps3);
  EXPECT_EQ(m.force_min_n, c.harness.force_min_n);
  EXPECT_EQ(m.force_max_n, c.harness.force_max_n);
  EXPECT_EQ(m.treadmill_speed_max_mps, c.treadmill.speed_max_mps);
  EXPECT_EQ(m.treadmill_accel_max_mps2, 0.3);
}

TEST(SafetyMessage, EveryFaultHasAStateACauseAndAText) {
  const DeviceConfig c;
  for (int i = 0; i < kNumFaults; ++i) {
    const Fault f = static_cast<Fault>(i);
    EXPECT_EQ(policy(f).fault, f);
    EXPECT_NE(state_for(f), SafeState::Normal) << fault_name(f);
    EXPECT_NE(cause_for(f), bws::safety_state_t::CAUSE_NONE) << fault_name(f);
    EXPECT_FALSE(fault_text(f, FaultDetail{}, c).empty()) << fault_name(f);
  }
}

TEST(SafetyMessage, FaultToStateTableIsTheDocumentedOne) {
  // docs/safety.md, "Fault -> state"; a change here is a change of the safety case.
  for (int s = 0; s < kNumSegments; ++s) EXPECT_EQ(state_for(imu_stale_fault(static_cast<Segment>(s))), SafeState::Degrade);
  EXPECT_EQ(state_for(Fault::PredictionMissing), SafeState::Degrade);
  EXPECT_EQ(state_for(Fault::PredictionImplausible), SafeState::Degrade);
  for (Fault f : {Fault::LiftHeartbeatLost, Fault::TreadmillHeartbeatLost, Fault::LoadCellRange, Fault::LoadCellStale,
                  Fault::LoadCellStuck, Fault::ScriptError, Fault::ScriptSilent, Fault::ConsoleLost,
                  Fault::OperatorPause, Fault::CaptureLost})
    EXPECT_EQ(state_for(f), SafeState::Hold) << fault_name(f);
  for (Fault f : {Fault::LiftDriveFault, Fault::TreadmillDriveFault, Fault::LiftDriveError, Fault::TreadmillDriveError,
                  Fault::BusOff, Fault::OperatorStop})
    EXPECT_EQ(state_for(f), SafeState::Stop) << fault_name(f);
}

TEST(StateReportSchedule, TenHertzOnAThousandHertzLoopKeepsItsGrid) {
  StateReportSchedule sched(10.0);
  std::vector<int64_t> due;
  for (int64_t t = 5'000; t < 5'000 + 1'000'000; t += 1'000)
    if (sched.due(t)) due.push_back(t);
  ASSERT_EQ(due.size(), 10u);
  for (size_t k = 0; k < due.size(); ++k) EXPECT_EQ(due[k], 5'000 + static_cast<int64_t>(k) * 100'000);
  // After a 350 ms stall the next report comes once, back on the grid.
  int reports = 0;
  for (int64_t t = 1'355'000; t < 1'405'000; t += 1'000) reports += sched.due(t);
  EXPECT_EQ(reports, 1);
  EXPECT_FALSE(sched.due(1'405'000 - 1'000));
  EXPECT_TRUE(sched.due(1'405'000));
  EXPECT_THROW(StateReportSchedule(0.0), Error);
}

TEST(TransitionQueue, OverflowIsCountedNotBlocking) {
  test::Rig r;
  const int toggles = 200;  // 2 transitions each (pause, resume) without draining
  for (int k = 0; k < toggles; ++k) {
    r.in.operator_pause = true;
    r.step();
    r.in.operator_resume = true;
    r.step();
  }
  EXPECT_EQ(r.sup.state(), SafeState::Normal);
  EXPECT_EQ(r.sup.dropped_transitions(), static_cast<uint64_t>(2 * toggles) - Supervisor::kQueueCapacity);
  const auto kept = r.drain();
  ASSERT_EQ(kept.size(), Supervisor::kQueueCapacity);
  EXPECT_EQ(kept.front().fault, Fault::OperatorPause);  // the oldest are kept
  EXPECT_EQ(kept.front().kind, TransitionKind::FaultRaised);
}

TEST(TransitionQueue, SpscRingHandsItemsAcrossThreadsInOrder) {
  SpscRing<int64_t, 64> ring;
  const int64_t n = 200'000;
  std::thread producer([&] {
    for (int64_t i = 0; i < n;)
      if (ring.push(i)) ++i;
  });
  int64_t expected = 0;
  bool in_order = true;
  while (expected < n) {
    int64_t v;
    if (!ring.pop(v)) continue;
    in_order = in_order && v == expected;
    ++expected;
  }
  producer.join();
  EXPECT_TRUE(in_order);
  EXPECT_EQ(ring.size(), 0u);
}

}  // namespace
}  // namespace bws::supervisor
