// The state machine: states only escalate on their own (normal < degrade <
// hold < stop); going back is an explicit resume, accepted only when no cause
// is active; stop is final.
#include "core/error.hpp"
#include "rig.hpp"
#include "session/supervisor/safety_message.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace bws::supervisor {
namespace {

using ::testing::HasSubstr;
using test::Rig;

void starve_imu(Rig& r, Segment s) {
  r.imu_alive[index(s)] = false;
  r.run_until(r.in.t_us + 60'000);
  ASSERT_EQ(r.sup.state(), SafeState::Degrade);
}

TEST(Escalation, SupervisorRefusesAnInvalidConfig) {
  DeviceConfig c;
  c.source = "bad_lift.json";
  c.watchdogs.imu_stale_s = 0;
  try {
    Supervisor sup(c);
    FAIL() << "accepted a zero IMU timeout";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad_lift.json: watchdogs.imu_stale_s (0) must be positive"));
  }
}

TEST(Escalation, DriveFaultDuringDegradeStops) {
  Rig r;
  starve_imu(r, Segment::ThighL);
  r.in.lift.state = devices::DriveState::Fault;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Stop);
  const auto ts = r.drain();
  ASSERT_EQ(ts.size(), 2u);
  EXPECT_EQ(ts[0].fault, Fault::ImuStaleThighL);
  EXPECT_EQ(ts[0].from, SafeState::Normal);
  EXPECT_EQ(ts[0].to, SafeState::Degrade);
  EXPECT_EQ(ts[1].fault, Fault::LiftDriveFault);
  EXPECT_EQ(ts[1].from, SafeState::Degrade);
  EXPECT_EQ(ts[1].to, SafeState::Stop);
  EXPECT_LT(ts[0].t_us, ts[1].t_us);
}

TEST(Escalation, LesserFaultDuringHoldIsPublishedWithoutLoweringTheState) {
  Rig r;
  r.in.operator_pause = true;
  r.step();
  ASSERT_EQ(r.sup.state(), SafeState::Hold);
  r.drain();
  r.imu_alive[index(Segment::Pelvis)] = false;
  r.run_until(r.in.t_us + 60'000);
  EXPECT_EQ(r.sup.state(), SafeState::Hold);
  const auto ts = r.drain();
  ASSERT_EQ(ts.size(), 1u);
  EXPECT_EQ(ts[0].fault, Fault::ImuStalePelvis);
  EXPECT_EQ(ts[0].from, SafeState::Hold);
  EXPECT_EQ(ts[0].to, SafeState::Hold);
  const auto m = format_transition(ts[0], r.config);
  EXPECT_EQ(m.state, bws::safety_state_t::STATE_HOLD);
  EXPECT_EQ(m.cause, bws::safety_state_t::CAUSE_IMU_STALE);
}

TEST(Escalation, SimultaneousFaultsPublishTheMostSevereFirst) {
  Rig r;
  r.in.script_error = true;   // hold
  r.in.bus_off = true;        // stop
  r.in.last_cycle_end_us = r.in.t_us;
  r.in.last_refused_prediction_us = r.in.t_us;  // degrade
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Stop);
  const auto ts = r.drain();
  ASSERT_EQ(ts.size(), 3u);
  EXPECT_EQ(ts[0].fault, Fault::BusOff);
  EXPECT_EQ(ts[0].from, SafeState::Normal);
  EXPECT_EQ(ts[0].to, SafeState::Stop);
  EXPECT_EQ(ts[1].fault, Fault::ScriptError);
  EXPECT_EQ(ts[1].from, SafeState::Stop);
  EXPECT_EQ(ts[2].fault, Fault::PredictionImplausible);
  EXPECT_EQ(ts[2].to, SafeState::Stop);
}

TEST(Escalation, NoDeEscalationWithoutResume) {
  Rig r;
  starve_imu(r, Segment::ShankL);
  r.imu_alive[index(Segment::ShankL)] = true;  // the sensor comes back
  r.run_until(r.in.t_us + 2'000'000);
  EXPECT_TRUE(r.sup.active().empty());
  EXPECT_EQ(r.sup.state(), SafeState::Degrade);

  r.in.operator_resume = true;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Normal);
  const auto ts = r.drain();
  ASSERT_EQ(ts.size(), 2u);
  EXPECT_EQ(ts[1].kind, TransitionKind::Resumed);
  EXPECT_EQ(ts[1].from, SafeState::Degrade);
  EXPECT_EQ(ts[1].to, SafeState::Normal);
  const auto m = format_transition(ts[1], r.config);
  EXPECT_EQ(m.cause, bws::safety_state_t::CAUSE_OPERATOR);
  EXPECT_EQ(m.text, "operator resume: degrade -> normal");
}

TEST(Escalation, ALostCaptureHoldsWithItsCauseAndIsNeverResumed) {
  Rig r;
  r.in.capture_lost = true;
  r.step();
  r.in.capture_lost = false;  // the loop reports it once; the supervisor latches it
  EXPECT_EQ(r.sup.state(), SafeState::Hold);
  auto ts = r.drain();
  ASSERT_EQ(ts.size(), 1u);
  EXPECT_EQ(ts[0].fault, Fault::CaptureLost);
  const auto m = format_transition(ts[0], r.config);
  EXPECT_EQ(m.cause, bws::safety_state_t::CAUSE_CAPTURE);
  EXPECT_EQ(m.text, "capture lost: the session can no longer be recorded");
  r.run_until(r.in.t_us + 50'000);
  r.in.operator_resume = true;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Hold) << "unrecorded motion with a patient is not resumed";
  ts = r.drain();
  ASSERT_EQ(ts.size(), 1u);
  EXPECT_EQ(ts[0].kind, TransitionKind::ResumeRefused);
  EXPECT_EQ(format_transition(ts[0], r.config).text, "resume refused: capture_lost still active");
}

TEST(Escalation, ResumeRefusedWhileACausePersists) {
  Rig r;
  r.in.operator_pause = true;
  r.step();
  r.script_alive = false;  // protocol host goes silent while paused
  r.run_until(r.in.t_us + 100'000);
  ASSERT_TRUE(r.sup.active().has(Fault::ScriptSilent));
  r.drain();

  r.in.operator_resume = true;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Hold);
  EXPECT_TRUE(r.sup.active().has(Fault::OperatorPause)) << "a refused resume changes nothing";
  auto ts = r.drain();
  ASSERT_EQ(ts.size(), 1u);
  EXPECT_EQ(ts[0].kind, TransitionKind::ResumeRefused);
  EXPECT_EQ(ts[0].fault, Fault::ScriptSilent);
  const auto m = format_transition(ts[0], r.config);
  EXPECT_EQ(m.text, "resume refused: script_silent still active");
  EXPECT_EQ(m.cause, bws::safety_state_t::CAUSE_SCRIPT_ERROR);
  EXPECT_EQ(m.state, bws::safety_state_t::STATE_HOLD);

  r.script_alive = true;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Hold) << "a cleared cause alone does not resume";
  r.in.operator_resume = true;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Normal);
  EXPECT_TRUE(r.sup.active().empty());
}

TEST(Escalation, PauseAndResumeInOneTickKeepsThePause) {
  Rig r;
  r.in.operator_pause = true;
  r.step();
  r.in.operator_pause = true;
  r.in.operator_resume = true;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Hold);
  const auto ts = r.drain();
  ASSERT_EQ(ts.size(), 2u);
  EXPECT_EQ(ts[1].kind, TransitionKind::ResumeRefused);
  EXPECT_EQ(ts[1].fault, Fault::OperatorPause);
}

TEST(Escalation, StopIsFinal) {
  Rig r;
  r.in.lift.error_code = 0x8611;
  r.step();
  ASSERT_EQ(r.sup.state(), SafeState::Stop);
  r.in.lift.error_code = 0;  // the error clears (e.g. after a fault reset)
  r.run_until(r.in.t_us + 100'000);
  EXPECT_TRUE(r.sup.active().empty());
  r.drain();
  r.in.operator_resume = true;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Stop);
  const auto ts = r.drain();
  ASSERT_EQ(ts.size(), 1u);
  EXPECT_EQ(ts[0].kind, TransitionKind::ResumeRefused);
  EXPECT_EQ(ts[0].fault, Fault::LiftDriveError);
  EXPECT_THAT(format_transition(ts[0], r.config).text, HasSubstr("stop is final for the session (stopped by lift_drive_error)"));
}

TEST(Escalation, ResumeInNormalDoesNothing) {
  Rig r;
  r.in.operator_resume = true;
  r.step();
  EXPECT_EQ(r.sup.state(), SafeState::Normal);
  EXPECT_TRUE(r.drain().empty());
}

TEST(Escalation, AFaultThatReturnsAfterResumeIsRaisedAgain) {
  Rig r;
  for (int round = 0; round < 3; ++round) {
    starve_imu(r, Segment::ThighR);
    r.imu_alive[index(Segment::ThighR)] = true;
    r.step();
    r.in.operator_resume = true;
    r.step();
    ASSERT_EQ(r.sup.state(), SafeState::Normal) << round;
  }
  const auto ts = r.drain();
  ASSERT_EQ(ts.size(), 6u);
  for (size_t i = 0; i < ts.size(); i += 2) {
    EXPECT_EQ(ts[i].fault, Fault::ImuStaleThighR);
    EXPECT_EQ(ts[i].to, SafeState::Degrade);
    EXPECT_EQ(ts[i + 1].kind, TransitionKind::Resumed);
  }
}

TEST(Escalation, PeriodicStateMessageNamesReasonAndActiveCauses) {
  Rig r;
  auto m = format_state(r.sup.snapshot(), r.config);
  EXPECT_EQ(m.state, bws::safety_state_t::STATE_NORMAL);
  EXPECT_EQ(m.cause, bws::safety_state_t::CAUSE_NONE);
  EXPECT_EQ(m.text, "normal");

  r.in.lift.heartbeat_ok = false;
  r.step();
  r.in.operator_pause = true;
  r.step();
  m = format_state(r.sup.snapshot(), r.config);
  EXPECT_EQ(m.utime, r.in.t_us);
  EXPECT_EQ(m.state, bws::safety_state_t::STATE_HOLD);
  EXPECT_EQ(m.cause, bws::safety_state_t::CAUSE_HEARTBEAT_LOST);
  EXPECT_EQ(m.text, "hold after lift_heartbeat_lost; active: lift_heartbeat_lost, operator_pause");

  r.in.lift.heartbeat_ok = true;
  r.step();
  EXPECT_EQ(format_state(r.sup.snapshot(), r.config).text, "hold after lift_heartbeat_lost; active: operator_pause");
  r.in.operator_resume = true;
  r.step();
  EXPECT_EQ(format_state(r.sup.snapshot(), r.config).text, "normal");
}

TEST(Escalation, SameInputsGiveTheSameTransitions) {
  auto run = [] {
    Rig r(DeviceConfig{}, 42);
    r.run_until(r.in.t_us + 200'000);
    r.force_frozen = true;
    r.run_until(r.in.t_us + 700'000);
    r.in.lift.state = devices::DriveState::FaultReactionActive;
    r.step();
    std::vector<std::pair<int64_t, int>> out;
    for (const auto& t : r.drain()) out.emplace_back(t.t_us, static_cast<int>(t.fault));
    return out;
  };
  const auto a = run();
  EXPECT_EQ(a.size(), 2u);
  EXPECT_EQ(a, run());
}

}  // namespace
}  // namespace bws::supervisor
