// CiA 402 pure logic: statusword decode by the 0x004F / 0x006F masks,
// controlword commands, the master planner against the slave state machine.
#include "hardware/canopen/cia402/state_machine.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace bws::cia402 {
namespace {

using S = DriveState;

TEST(Cia402Statusword, DecodesTheEightStatesByTheirMasks) {
  struct Case { uint16_t sw; S state; };
  // Patterns from CiA 402 table "state coding", with unrelated bits set on
  // top (voltage enabled 0x10, warning 0x80, remote 0x200, target reached
  // 0x400, mode bits 0x3000) that the masks must ignore.
  const std::vector<Case> cases = {
      {0x0000, S::NotReadyToSwitchOn}, {0x0250 & ~0x0010, S::SwitchOnDisabled}, {0x0231, S::ReadyToSwitchOn},
      {0x0233, S::SwitchedOn},          {0x1637, S::OperationEnabled},          {0x0217, S::QuickStopActive},
      {0x021F, S::FaultReactionActive}, {0x0218, S::Fault},                     {0x0020, S::NotReadyToSwitchOn},
      {0x0060, S::SwitchOnDisabled},    {0x0008 | 0x0080, S::Fault}};
  for (const auto& c : cases) {
    S s = S::Fault;
    ASSERT_TRUE(decode_statusword(c.sw, s)) << std::hex << c.sw;
    EXPECT_EQ(s, c.state) << std::hex << "0x" << c.sw;
  }
}

TEST(Cia402Statusword, RejectsPatternsThatAreNoState) {
  S s = S::SwitchedOn;
  EXPECT_FALSE(decode_statusword(0x0001, s));  // ready bit alone, quick stop bit clear
  EXPECT_FALSE(decode_statusword(0x0003, s));
  EXPECT_FALSE(decode_statusword(0x0041, s));  // switch on disabled + ready: contradictory
  EXPECT_EQ(s, S::SwitchedOn) << "state must be left unchanged";
}

TEST(Cia402Statusword, StateBitsRoundTrip) {
  for (int i = 0; i <= 7; ++i) {
    const S state = static_cast<S>(i);
    S back = S::NotReadyToSwitchOn;
    ASSERT_TRUE(decode_statusword(statusword_state_bits(state) | sw::kRemote, back));
    EXPECT_EQ(back, state) << devices::drive_state_name(state);
  }
}

TEST(Cia402Controlword, DecodesCommands) {
  EXPECT_EQ(decode_controlword(0x0000), Command::DisableVoltage);
  EXPECT_EQ(decode_controlword(0x0002), Command::QuickStop);
  EXPECT_EQ(decode_controlword(0x000B), Command::QuickStop);  // enable op set, quick stop bit low
  EXPECT_EQ(decode_controlword(0x0006), Command::Shutdown);
  EXPECT_EQ(decode_controlword(0x000E), Command::Shutdown);
  EXPECT_EQ(decode_controlword(0x0007), Command::SwitchOn);
  EXPECT_EQ(decode_controlword(0x000F), Command::EnableOperation);
  EXPECT_EQ(decode_controlword(0x001F), Command::EnableOperation);  // + mode bit 4
  EXPECT_EQ(decode_controlword(0x0080), Command::FaultReset);
  EXPECT_STREQ(command_name(Command::Shutdown), "shutdown");
}

// Runs the planner against the slave until `wanted` or max steps.
S walk(S start, S wanted, int& steps, SlaveInputs base = {}) {
  S state = start;
  uint16_t prev = 0;
  for (steps = 0; steps < 10 && state != wanted; ++steps) {
    const uint16_t c = plan_controlword(state, wanted, prev);
    base.controlword = c;
    base.previous_controlword = prev;
    state = slave_next_state(state, base);
    prev = c;
  }
  return state;
}

TEST(Cia402Planner, WalksEveryStateToOperationEnabled) {
  const std::vector<std::pair<S, int>> expected_steps = {
      {S::NotReadyToSwitchOn, 4}, {S::SwitchOnDisabled, 3}, {S::ReadyToSwitchOn, 2}, {S::SwitchedOn, 1},
      {S::OperationEnabled, 0},   {S::QuickStopActive, 1},  {S::Fault, 4},           {S::FaultReactionActive, 5}};
  for (const auto& [start, n] : expected_steps) {
    int steps = 0;
    EXPECT_EQ(walk(start, S::OperationEnabled, steps), S::OperationEnabled) << devices::drive_state_name(start);
    EXPECT_EQ(steps, n) << devices::drive_state_name(start);
  }
}

TEST(Cia402Planner, EmitsTheStandardControlwords) {
  EXPECT_EQ(plan_controlword(S::SwitchOnDisabled, S::OperationEnabled, 0), 0x06);
  EXPECT_EQ(plan_controlword(S::ReadyToSwitchOn, S::OperationEnabled, 0x06), 0x07);
  EXPECT_EQ(plan_controlword(S::SwitchedOn, S::OperationEnabled, 0x07), 0x0F);
  EXPECT_EQ(plan_controlword(S::OperationEnabled, S::QuickStopActive, 0x0F), 0x02);
  EXPECT_EQ(plan_controlword(S::OperationEnabled, S::SwitchOnDisabled, 0x0F), 0x00);
  EXPECT_EQ(plan_controlword(S::Fault, S::OperationEnabled, 0x00), 0x80);
  EXPECT_EQ(plan_controlword(S::Fault, S::OperationEnabled, 0x80), 0x00) << "the reset needs a fresh rising edge";
  EXPECT_EQ(plan_controlword(S::SwitchedOn, S::QuickStopActive, 0x07), 0x00) << "no quick stop below operation";
}

TEST(Cia402Slave, RefusingDriveStaysSwitchOnDisabled) {
  SlaveInputs in;
  in.refuse_enable = true;
  int steps = 0;
  EXPECT_EQ(walk(S::SwitchOnDisabled, S::OperationEnabled, steps, in), S::SwitchOnDisabled);
  EXPECT_EQ(steps, 10);
}

TEST(Cia402Slave, FaultReactionThenFaultAndResetOnlyOnEdgeWithCauseGone) {
  SlaveInputs in;
  in.controlword = 0x0F;
  in.previous_controlword = 0x0F;
  in.fault_present = true;
  S s = slave_next_state(S::OperationEnabled, in);
  EXPECT_EQ(s, S::FaultReactionActive);
  s = slave_next_state(s, in);
  EXPECT_EQ(s, S::Fault);
  in.controlword = 0x80;
  in.previous_controlword = 0x00;
  EXPECT_EQ(slave_next_state(s, in), S::Fault) << "cause still present";
  in.fault_present = false;
  in.previous_controlword = 0x80;
  EXPECT_EQ(slave_next_state(s, in), S::Fault) << "bit 7 held high is no edge";
  in.previous_controlword = 0x00;
  EXPECT_EQ(slave_next_state(s, in), S::SwitchOnDisabled);
}

TEST(Cia402Slave, QuickStopStaysActiveUntilDisableOrEnable) {
  SlaveInputs in;
  in.controlword = 0x02;
  S s = slave_next_state(S::OperationEnabled, in);
  EXPECT_EQ(s, S::QuickStopActive);
  EXPECT_TRUE(power_stage_on(s)) << "a lift holds its load in quick stop";
  EXPECT_EQ(slave_next_state(s, in), S::QuickStopActive);
  in.controlword = 0x0F;
  EXPECT_EQ(slave_next_state(s, in), S::OperationEnabled);  // transition 16
  in.controlword = 0x00;
  EXPECT_EQ(slave_next_state(s, in), S::SwitchOnDisabled);  // transition 12
  EXPECT_FALSE(power_stage_on(S::SwitchedOn));
}

TEST(Cia402Slave, OperationEnabledTransitionsDown) {
  SlaveInputs in;
  in.controlword = 0x07;
  EXPECT_EQ(slave_next_state(S::OperationEnabled, in), S::SwitchedOn);        // 5
  in.controlword = 0x06;
  EXPECT_EQ(slave_next_state(S::OperationEnabled, in), S::ReadyToSwitchOn);   // 8
  EXPECT_EQ(slave_next_state(S::SwitchedOn, in), S::ReadyToSwitchOn);         // 6
  in.controlword = 0x00;
  EXPECT_EQ(slave_next_state(S::ReadyToSwitchOn, in), S::SwitchOnDisabled);   // 7
  EXPECT_EQ(slave_next_state(S::SwitchedOn, in), S::SwitchOnDisabled);        // 10
}

}  // namespace
}  // namespace bws::cia402
