// Fault tests of the whole lift session (issue "motion", DESIGN.md §6): a
// hemiplegic subject walking under constant BWS at r = 0.4 (VCHA with the
// default LSTM for the prediction fault), one fault injected at 8 s, the
// session run as fast as possible on the SimClock. From the recorded session
// log each test checks the requirement:
//   "Each reaches its safe state within two control periods after its
//    configured timeout expires. In every fault test: the lift never falls
//    more than 10 mm below its position at the fault; the harness force never
//    falls below 50 % of the configured support."
// and that the state and cause are the ones docs/safety.md's table names,
// that no watchdog fired before the fault, that a timed watchdog did not fire
// before its timeout, and that the fault does not escalate beyond its state.
// Every fault runs on both simulated worlds: the rig straight on the plant
// (hardware/sim) and the drives behind a CAN bus with the real master drivers
// (hardware/simcan, `--drive virtual`); bus-off only on the latter.

#include "fault_run.hpp"

#include "core/error.hpp"
#include "support/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

namespace bws::test {
namespace {

using session::Strategy;
using ::testing::HasSubstr;

constexpr double kGravity = 9.81;
constexpr double kMaxDropMm = 10.0;        // the limit on the lift falling after a fault
constexpr double kMinSupportShare = 0.5;   // the harness force floor, share of r·m·g

// Where the configured timeout is counted from.
enum class Reference {
  FaultTime,        // the fault itself (faults the supervisor sees at once)
  LastReading,      // the last reading before the fault took effect: at most one period before it
  LastImuSample,    // the last valid sample (any sensor) at or before the fault
  PredictedCycleEnd, // the first cycle end of the predicted leg after the fault
  ForceFrozenSince   // when the reading the load cell froze at was first read
};

struct FaultCase {
  const char* fault;
  Strategy strategy;
  int8_t state;              // safety_state_t::STATE_*
  int32_t cause;             // safety_state_t::CAUSE_*
  double (*timeout_s)(const DeviceConfig&);
  Reference reference;
  // true: a watchdog measures the timeout, so the escalation must come after it
  // expires; false: the fault is reported at once (by the device or the host).
  bool waits_for_timeout;
};

double no_timeout(const DeviceConfig&) { return 0.0; }
double imu_stale(const DeviceConfig& c) { return c.watchdogs.imu_stale_s; }
double heartbeat(const DeviceConfig& c) { return c.watchdogs.heartbeat_timeout_s; }
double prediction(const DeviceConfig& c) { return c.watchdogs.prediction_timeout_s; }
double stuck_window(const DeviceConfig& c) { return c.load_cell.stuck_window_s; }

// One fault on one rig.
struct FaultTest {
  FaultCase fault;
  bool can_bus;
};
std::string test_name(const ::testing::TestParamInfo<FaultTest>& info) {
  return std::string(info.param.fault.fault) + (info.param.can_bus ? "_can" : "_sim");
}
void PrintTo(const FaultTest& t, std::ostream* os) {
  *os << t.fault.fault << (t.can_bus ? " on the CAN rig" : " on the sim rig");
}

int64_t reference_us(const FaultCase& c, const FaultRun& run) {
  switch (c.reference) {
    case Reference::FaultTime: return run.fault_us;
    case Reference::LastReading: return run.fault_us - run.control_period_us();
    case Reference::LastImuSample: {
      int64_t earliest = run.fault_us;
      for (const int64_t t : run.last_imu_sample_us) earliest = std::min(earliest, t);
      return earliest;
    }
    case Reference::PredictedCycleEnd: return run.first_predicted_cycle_end_after_fault_us();
    case Reference::ForceFrozenSince: {
      const safety_state_t* first = run.first_escalation();
      return first ? run.force_constant_since_us(first->utime) : -1;
    }
  }
  return run.fault_us;
}

class LiftFault : public ::testing::TestWithParam<FaultTest> {};

TEST_P(LiftFault, ReachesItsSafeStateInTimeAndKeepsThePatientSupported) {
  const FaultCase& c = GetParam().fault;
  TempDir tmp("bws-lift-fault");
  FaultRunOptions o;
  o.can_bus = GetParam().can_bus;
  o.fault = c.fault;
  o.strategy = c.strategy;
  if (c.strategy != Strategy::ConstantBws) o.model_path = BWS_DEFAULT_MODEL;
  const FaultRun run = run_fault_session(o, tmp.path());

  // The supervisor's reaction, from BWS_SAFETY.
  const safety_state_t* first = run.first_escalation();
  ASSERT_NE(first, nullptr) << c.fault << ": the session never left normal";
  EXPECT_GE(first->utime, run.fault_us) << "escalated before the fault: " << first->text;
  EXPECT_EQ(first->previous_state, safety_state_t::STATE_NORMAL) << first->text;
  EXPECT_EQ(first->state, c.state) << first->text;
  EXPECT_EQ(first->cause, c.cause) << first->text;

  const int64_t ref = reference_us(c, run);
  ASSERT_GE(ref, 0) << "no reference time for the timeout (no predicted cycle ended after the fault?)";
  const int64_t timeout_us = std::llround(c.timeout_s(run.device) * 1e6);
  const int64_t deadline_us = ref + timeout_us + 2 * run.control_period_us();
  EXPECT_LE(first->utime, deadline_us) << "reached " << first->text << " at " << first->utime
                                       << " us; timeout expired at " << ref + timeout_us << " us";
  if (c.reference == Reference::ForceFrozenSince) {  // the frozen value is the reading at the fault
    EXPECT_GE(ref, run.fault_us - 2 * run.control_period_us());
    EXPECT_LE(ref, run.fault_us + 2 * run.control_period_us());
  }
  if (c.waits_for_timeout) {
    EXPECT_GT(first->utime, ref + timeout_us) << "fired before its timeout: " << first->text;
  }

  // The fault does not escalate beyond its state, and the state holds to the end.
  for (const safety_state_t& s : run.safety) EXPECT_LE(s.state, c.state) << "at " << s.utime << ": " << s.text;
  ASSERT_FALSE(run.safety.empty());
  EXPECT_EQ(run.safety.back().state, c.state) << run.safety.back().text;

  // The patient: against the plant's truth (LiftSession::summary()).
  ASSERT_TRUE(run.lift.contains("lift_drop_after_fault_mm")) << run.lift.dump();
  // The configured support: constant BWS holds r·m·g by force; VCHA supports
  // by position and promises only a taut harness, the device's pretension,
  // which its slack guard keeps (docs/faults.md, "configured support").
  const double support_n = c.strategy == Strategy::ConstantBws ? o.support_ratio * run.body_mass_kg * kGravity
                                                               : run.device.harness.pretension_n;
  const double min_force_n = run.lift["min_force_after_fault_n"].get<double>();
  // The measured figures, one line per fault (docs/faults.md quotes them).
  std::printf("[ figures  ] %s %s: %s after %.1f ms (deadline %.1f ms after the fault), lift drop %.1f mm "
              "(below the fault position %.1f mm), min force %.1f N (floor %.1f N)\n",
              c.fault, o.can_bus ? "can" : "sim", first->text.c_str(), (first->utime - run.fault_us) * 1e-3,
              (deadline_us - run.fault_us) * 1e-3, run.lift["lift_drop_after_fault_mm"].get<double>(),
              run.lift.value("lift_drop_below_fault_position_mm", -1.0), min_force_n, kMinSupportShare * support_n);
  // lift_drop_after_fault_mm is counted from the gait trough of the 2 s before
  // the fault (force control moves the lift with the pelvis, ±2 cm a step).
  // Where the state holds the lift by position (hold, stop) it must not fall
  // below its position at the fault either: the requirement's own words.
  EXPECT_LE(run.lift["lift_drop_after_fault_mm"].get<double>(), kMaxDropMm);
  ASSERT_TRUE(run.lift.contains("lift_drop_below_fault_position_mm")) << run.lift.dump();
  const double below_fault_mm = run.lift["lift_drop_below_fault_position_mm"].get<double>();
  if (c.state >= safety_state_t::STATE_HOLD) {
    EXPECT_LE(below_fault_mm, kMaxDropMm) << "below the lift's position at the fault";
  }
  EXPECT_GE(min_force_n, kMinSupportShare * support_n)
      << "support " << support_n << " N; measured minimum between fault and reaction "
      << run.min_measured_force_n(run.fault_us, first->utime) << " N, after the reaction "
      << run.min_measured_force_n(first->utime, INT64_MAX) << " N";
}

const FaultCase kCases[] = {
    {"imu_dropout", Strategy::ConstantBws, safety_state_t::STATE_DEGRADE, safety_state_t::CAUSE_IMU_STALE, imu_stale,
     Reference::LastImuSample, true},
    // The simulated drive's heartbeat consumer reports the loss at once (heartbeat_ok = false).
    {"lift_heartbeat_lost", Strategy::ConstantBws, safety_state_t::STATE_HOLD, safety_state_t::CAUSE_HEARTBEAT_LOST,
     heartbeat, Reference::FaultTime, false},
    // Heartbeat still reported but no fresh feedback: the heartbeat_timeout_s watchdog.
    {"lift_dropout", Strategy::ConstantBws, safety_state_t::STATE_HOLD, safety_state_t::CAUSE_HEARTBEAT_LOST, heartbeat,
     Reference::LastReading, true},
    {"lift_drive_fault", Strategy::ConstantBws, safety_state_t::STATE_STOP, safety_state_t::CAUSE_DRIVE_FAULT,
     no_timeout, Reference::FaultTime, false},
    {"load_cell_over_range", Strategy::ConstantBws, safety_state_t::STATE_HOLD, safety_state_t::CAUSE_LOADCELL_RANGE,
     no_timeout, Reference::FaultTime, false},
    {"load_cell_stuck", Strategy::ConstantBws, safety_state_t::STATE_HOLD, safety_state_t::CAUSE_LOADCELL_STUCK,
     stuck_window, Reference::ForceFrozenSince, true},
    {"prediction_missing", Strategy::Vcha, safety_state_t::STATE_DEGRADE, safety_state_t::CAUSE_PREDICTION, prediction,
     Reference::PredictedCycleEnd, true},
    {"script_error", Strategy::ConstantBws, safety_state_t::STATE_HOLD, safety_state_t::CAUSE_SCRIPT_ERROR, no_timeout,
     Reference::FaultTime, false},
};
// Only the CAN rig has a bus to lose.
const FaultCase kBusOff{"bus_off", Strategy::ConstantBws, safety_state_t::STATE_STOP, safety_state_t::CAUSE_BUS_OFF,
                        no_timeout, Reference::FaultTime, false};

std::vector<FaultTest> all_tests() {
  std::vector<FaultTest> tests;
  for (const bool can_bus : {false, true})
    for (const FaultCase& c : kCases) tests.push_back({c, can_bus});
  tests.push_back({kBusOff, true});
  return tests;
}
INSTANTIATE_TEST_SUITE_P(Session, LiftFault, ::testing::ValuesIn(all_tests()), test_name);

// Without a fault no watchdog fires: the lower bounds above mean something.
TEST(LiftFaultBaseline, NoFaultNoEscalation) {
  for (const Strategy strategy : {Strategy::ConstantBws, Strategy::Vcha}) {
    TempDir tmp("bws-lift-fault");
    FaultRunOptions o;
    o.strategy = strategy;
    if (strategy != Strategy::ConstantBws) o.model_path = BWS_DEFAULT_MODEL;
    const FaultRun run = run_fault_session(o, tmp.path());
    const safety_state_t* first = run.first_escalation();
    EXPECT_EQ(first, nullptr) << session::strategy_name(strategy) << ": " << (first ? first->text : "");
    EXPECT_FALSE(run.lift.contains("lift_drop_after_fault_mm"));
    EXPECT_FALSE(run.safety.empty());  // the 10 Hz state report is there
    if (strategy == Strategy::Vcha) {
      EXPECT_GT(run.first_predicted_cycle_end_after_fault_us(), 0);
    }
  }
}

TEST(LiftFaultInput, UnknownFaultNameIsRefusedWithTheKnownNames) {
  TempDir tmp("bws-lift-fault");
  FaultRunOptions o;
  o.fault = "lift_explodes";
  try {
    run_fault_session(o, tmp.path());
    FAIL() << "an unknown fault name was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown fault 'lift_explodes'"));
    EXPECT_THAT(e.what(), HasSubstr("load_cell_stuck"));
    EXPECT_THAT(e.what(), HasSubstr("prediction_missing"));
  }
}

TEST(LiftFaultInput, ScheduledFaultTextMustBeNameAtSeconds) {
  const session::ScheduledFault f = session::parse_scheduled_fault("load_cell_stuck@8.5");
  EXPECT_EQ(f.name, "load_cell_stuck");
  EXPECT_DOUBLE_EQ(f.t_s, 8.5);
  try {
    session::parse_scheduled_fault("load_cell_stuck");
    FAIL() << "accepted a fault without a time";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("fault 'load_cell_stuck' must read NAME@SECONDS"));
  }
  try {
    session::parse_scheduled_fault("script_error@soon");
    FAIL() << "accepted a non-numeric time";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("time 'soon' is not a non-negative number"));
  }
}

}  // namespace
}  // namespace bws::test
