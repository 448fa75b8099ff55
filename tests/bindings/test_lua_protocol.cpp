// Protocols that work: speed, waits on cycles and time, blending, capture
// marks, clipped requests, argument checking and determinism.

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "bindings/lua_test_support.hpp"

namespace bws::test {
namespace {

using lua::ProtocolRunner;
using ::testing::ElementsAre;
using Status = ProtocolRunner::Status;

class LuaProtocolTest : public ::testing::Test {
 protected:
  TempDir dir{"bws-lua"};
  FakeHost host;
  std::string protocol(const std::string& text) { return write_file(dir.path() / "protocols" / "p.lua", text); }
};

TEST_F(LuaProtocolTest, SpeedCyclesBlendCaptureFinish) {
  const std::string path = protocol(
      "bws.protocol.phase('warmup')\n"
      "local v, clipped = bws.treadmill.set_speed(0.8, 0.2)\n"
      "assert(v == 0.8 and clipped == false)\n"
      "bws.capture.start('baseline')\n"
      "bws.wait.cycles(3, 'right')\n"
      "bws.capture.mark('three right cycles')\n"
      "bws.protocol.phase('blend')\n"
      "bws.lift.set_mode('blend')\n"
      "for i = 1, 4 do\n"
      "  bws.lift.set_beta(i * 0.25)\n"
      "  bws.wait.seconds(0.5)\n"
      "end\n"
      "bws.capture.stop()\n");
  ProtocolRunner runner(host);
  ASSERT_EQ(runner.start(path), Status::Running) << runner.error();
  // Nothing moves past the cycle wait until the host has three right cycles.
  for (int i = 0; i < 5; ++i) EXPECT_EQ(runner.step(0.1 * i), Status::Running);
  EXPECT_EQ(host.calls.size(), 3u);
  host.finish_cycle("left");
  host.finish_cycle("right");
  host.finish_cycle("right");
  EXPECT_EQ(runner.step(0.5), Status::Running);
  EXPECT_EQ(host.calls.size(), 3u);
  host.finish_cycle("right");
  // 4 waits of 0.5 s at 0.1 s steps: finished within 25 more steps.
  double t = 0.6;
  int steps = 0;
  while (runner.step(t) == Status::Running && steps < 100) {
    t += 0.1;
    ++steps;
  }
  ASSERT_EQ(runner.status(), Status::Finished) << runner.error();
  EXPECT_GE(steps, 19);
  EXPECT_LE(steps, 25);
  EXPECT_THAT(host.calls,
              ElementsAre("phase warmup", "set_treadmill_speed 0.8 ramp 0.2 -> 0.8", "capture_start baseline",
                          "mark three right cycles", "phase blend", "set_lift_mode blend", "set_beta 0.25 -> 0.25",
                          "set_beta 0.5 -> 0.5", "set_beta 0.75 -> 0.75", "set_beta 1 -> 1", "capture_stop"));
  EXPECT_TRUE(host.clips.empty());
  EXPECT_TRUE(runner.healthy());
}

// A time wait says when it ends, a cycle wait how many cycles it still
// needs and on which side, both where they wait (the protocol's line, not
// the helper's); a condition wait says nothing about its end.
TEST_F(LuaProtocolTest, AWaitSaysWhatItWaitsForAndWhere) {
  const std::string path = protocol(
      "local function pause(s) bws.wait.seconds(s) end\n"
      "bws.wait.cycles(3, 'right')\n"
      "pause(5)\n"
      "bws.wait.cycles(2)\n"
      "bws.wait.condition(function() return false end)\n");
  ProtocolRunner runner(host);
  ASSERT_EQ(runner.start(path), Status::Running) << runner.error();
  EXPECT_EQ(runner.wait().until_s, -HUGE_VAL);  // not started
  EXPECT_EQ(runner.wait().cycles, 0.0);
  EXPECT_EQ(runner.wait_site(), "");
  ASSERT_EQ(runner.step(1.0), Status::Running);
  EXPECT_EQ(runner.wait().until_s, -HUGE_VAL);
  EXPECT_EQ(runner.wait().cycles, 3.0);
  EXPECT_FALSE(runner.wait().either_side);
  EXPECT_EQ(runner.wait_site(), path + ":2");
  host.finish_cycle("right");
  host.finish_cycle("left");
  ASSERT_EQ(runner.step(1.1), Status::Running);
  EXPECT_EQ(runner.wait().cycles, 2.0);  // the left one does not count
  host.finish_cycle("right");
  host.finish_cycle("right");
  ASSERT_EQ(runner.step(1.5), Status::Running);
  EXPECT_EQ(runner.wait().until_s, 6.5);
  EXPECT_EQ(runner.wait().cycles, 0.0);
  EXPECT_EQ(runner.wait_site(), path + ":1");  // the innermost line of the protocol file: the helper's wait
  ASSERT_EQ(runner.step(6.4), Status::Running);
  EXPECT_EQ(runner.wait().until_s, 6.5);
  ASSERT_EQ(runner.step(6.5), Status::Running);
  EXPECT_EQ(runner.wait().cycles, 2.0);  // side "any"
  EXPECT_TRUE(runner.wait().either_side);
  EXPECT_EQ(runner.wait_site(), path + ":4");
  host.finish_cycle("left");
  host.finish_cycle("right");
  ASSERT_EQ(runner.step(6.6), Status::Running);
  EXPECT_EQ(runner.wait().until_s, -HUGE_VAL);  // in the condition wait now
  EXPECT_EQ(runner.wait().cycles, 0.0);
  EXPECT_EQ(runner.wait_site(), path + ":5");
}

TEST_F(LuaProtocolTest, ClippedRequestIsReportedAndGrantedValueReturned) {
  const std::string path = protocol(
      "local r, c = bws.lift.set_support_ratio(0.9)\n"
      "bws.protocol.log(('%.2f %s'):format(r, tostring(c)))\n"
      "local v, c2 = bws.treadmill.set_speed(-1)\n"
      "bws.protocol.log(('%.2f %s'):format(v, tostring(c2)))\n"
      "local m, refused = bws.lift.set_mode('vcha')\n"
      "bws.protocol.log(m .. ' ' .. tostring(refused))\n");
  host.vcha_allowed = false;
  ProtocolRunner runner(host);
  runner.start(path);
  ASSERT_EQ(run_steps(runner, host), Status::Finished) << runner.error();
  EXPECT_THAT(host.logs, ElementsAre("0.60 true", "0.00 true", "constant true"));
  EXPECT_THAT(host.clips, ElementsAre("bws.lift.set_support_ratio 0.9 -> 0.6 (support_ratio max 0.6)",
                                      "bws.treadmill.set_speed -1 -> 0 (speed min 0)",
                                      "bws.lift.set_mode 0 -> 0 (vcha needs a valid prediction)"));
}

struct BadCall {
  const char* call;
  const char* message;
};

class LuaArgumentTest : public LuaProtocolTest, public ::testing::WithParamInterface<BadCall> {};

TEST_P(LuaArgumentTest, WrongArgumentNamesTheFunction) {
  const std::string path = protocol(std::string("local ok = true\n") + GetParam().call + "\n");
  ProtocolRunner runner(host);
  runner.start(path);
  EXPECT_EQ(run_steps(runner, host, 3), Status::Error);
  EXPECT_EQ(runner.error(), path + ":2: " + GetParam().message);
  EXPECT_TRUE(host.calls.empty());
}

INSTANTIATE_TEST_SUITE_P(
    Bindings, LuaArgumentTest,
    ::testing::Values(
        BadCall{"bws.lift.set_beta('0.5')", "bad argument #1 to 'bws.lift.set_beta' (number expected, got string)"},
        BadCall{"bws.lift.set_beta(0/0)", "bad argument #1 to 'bws.lift.set_beta' (number expected, got NaN)"},
        BadCall{"bws.lift.set_support_ratio()",
                "bad argument #1 to 'bws.lift.set_support_ratio' (number expected, got no value)"},
        BadCall{"bws.treadmill.set_speed(1, math.huge)",
                "bad argument #2 to 'bws.treadmill.set_speed' (finite number expected, got inf)"},
        BadCall{"bws.treadmill.set_speed(1, -0.5)",
                "bad argument #2 to 'bws.treadmill.set_speed' (ramp must be >= 0 m/s^2 (0 = the device's limit), "
                "got -0.5)"},
        BadCall{"bws.lift.set_mode('fly')",
                "bad argument #1 to 'bws.lift.set_mode' (expected 'constant', 'vcha' or 'blend', got 'fly')"},
        // A long word is echoed cut short, not whole into the error and the capture.
        BadCall{"bws.lift.set_mode(string.rep('x', 1e6))",
                "bad argument #1 to 'bws.lift.set_mode' (expected 'constant', 'vcha' or 'blend', got "
                "'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...' (1000000 bytes))"},
        BadCall{"bws.imu.status(string.rep('s', 41))",
                "bad argument #1 to 'bws.imu.status' (unknown IMU segment 'ssssssssssssssssssssssssssssssssssssssss...' "
                "(41 bytes))"},
        BadCall{"bws.lift.set_gains({[string.rep('k', 50)] = 1})",
                "bad argument #1 to 'bws.lift.set_gains' (unknown gain 'kkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkk...' "
                "(50 bytes) (known: admittance_bandwidth, admittance_damping, tracking_gain, beta_rate, ratio_rate, "
                "prediction_feedforward))"},
        BadCall{"bws.wait.cycles(1, string.rep('y', 60))",
                "bad argument #2 to 'bws.wait.cycles' (expected 'right', 'left' or 'any', got "
                "'yyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyy...' (60 bytes))"},
        BadCall{"bws.kinematics.cycles_completed('up')",
                "bad argument #1 to 'bws.kinematics.cycles_completed' (expected 'right', 'left' or 'any', got 'up')"},
        BadCall{"bws.capture.mark(12)", "bad argument #1 to 'bws.capture.mark' (string expected, got number)"},
        // A NUL would cut the label short in the log (LCM strings end at one), and a path at it.
        BadCall{"bws.capture.mark('seg\\0ment')",
                "bad argument #1 to 'bws.capture.mark' (string holds a NUL byte at position 4)"},
        BadCall{"bws.estimator.swap_model('a.bwsm\\0../x')",
                "bad argument #1 to 'bws.estimator.swap_model' (string holds a NUL byte at position 7)"},
        BadCall{"bws.imu.status('foot_l')", "bad argument #1 to 'bws.imu.status' (unknown IMU segment 'foot_l')"},
        BadCall{"bws.estimator.swap_model('missing.model')",
                "bws.estimator.swap_model: missing.model: cannot open model file"},
        BadCall{"bws.wait.seconds('1')", "bad argument #1 to 'bws.wait.seconds' (number expected, got string)"},
        BadCall{"bws.wait.seconds(-1)", "bad argument #1 to 'bws.wait.seconds' (finite number >= 0 expected, got -1)"},
        BadCall{"bws.wait.seconds(0/0)", "bad argument #1 to 'bws.wait.seconds' (finite number >= 0 expected, got NaN)"},
        BadCall{"bws.wait.cycles(-(0/0))", "bad argument #1 to 'bws.wait.cycles' (integer >= 0 expected, got NaN)"},
        BadCall{"bws.wait.cycles(1.5)", "bad argument #1 to 'bws.wait.cycles' (integer >= 0 expected, got 1.5)"},
        BadCall{"bws.wait.cycles(2, 'up')",
                "bad argument #2 to 'bws.wait.cycles' (expected 'right', 'left' or 'any', got 'up')"},
        BadCall{"bws.wait.condition(true)",
                "bad argument #1 to 'bws.wait.condition' (function expected, got boolean)"},
        BadCall{"bws.on_cycle('f')", "bad argument #1 to 'bws.on_cycle' (function expected, got string)"}));

TEST_F(LuaProtocolTest, WaitConditionIsCheckedEveryStep) {
  const std::string path = protocol(
      "local checks = 0\n"
      "bws.wait.condition(function() checks = checks + 1; return bws.clock.now() >= 1.0 end)\n"
      "bws.protocol.log('checked ' .. checks)\n");
  ProtocolRunner runner(host);
  runner.start(path);
  ASSERT_EQ(run_steps(runner, host), Status::Finished) << runner.error();
  // host.now goes 0, 0.1, ... ; now >= 1.0 from the 11th step (float sum 0.1*10 < 1.0 -> 12th).
  ASSERT_EQ(host.logs.size(), 1u);
  EXPECT_THAT(host.logs[0], ::testing::AnyOf("checked 11", "checked 12"));
}

TEST_F(LuaProtocolTest, CallbacksReceiveEventsAndSafety) {
  const std::string path = protocol(
      "bws.on_cycle(function(ev)\n"
      "  bws.protocol.log(('%s %d %.1f %s %s'):format(ev.side, ev.index, ev.stance_pct, tostring(ev.paretic),\n"
      "    tostring(ev.stance_symmetry_pct)))\n"
      "end)\n"
      "bws.on_safety(function(state, cause) bws.protocol.log('safety ' .. state .. ' ' .. cause) end)\n"
      "bws.wait.condition(function() return false end)\n");
  ProtocolRunner runner(host);
  runner.start(path);
  runner.step(0.0);
  lua::CycleEvent ev;
  ev.index = 4;
  ev.side = "left";
  ev.stance_pct = 61.5;
  ev.paretic = true;
  ev.stance_symmetry_pct = std::nan("");
  runner.deliver_cycle(ev);
  ev.stance_symmetry_pct = 3.25;
  runner.deliver_cycle(ev);
  runner.deliver_safety("degrade", "imu thigh_r stale");
  EXPECT_EQ(runner.status(), Status::Running) << runner.error();
  EXPECT_THAT(host.logs,
              ElementsAre("left 4 61.5 true nil", "left 4 61.5 true 3.25", "safety degrade imu thigh_r stale"));
}

TEST_F(LuaProtocolTest, ReadsTheHost) {
  const std::string path = protocol(
      "local s = bws.session.info()\n"
      "local subj = bws.subject.info()\n"
      "local ok, bad = bws.imu.health()\n"
      "local q = bws.imu.status('thigh_r').quaternion\n"
      "local p = bws.estimator.prediction()\n"
      "print(s.seed, s.simulated, subj.pseudonym, subj.height_m, ok, bad[1], q[3], #p.com_height_m,\n"
      "      bws.kinematics.angles().hip_flexion_r, bws.lift.status().mode, bws.estimator.model())\n");
  ProtocolRunner runner(host);
  runner.start(path);
  ASSERT_EQ(run_steps(runner, host), Status::Finished) << runner.error();
  EXPECT_THAT(host.logs, ElementsAre("42\ttrue\tS07\t1.72\tfalse\tthigh_r\t0.7071\t100\t21.5\tconstant\tlstm-v1"));
}

std::vector<std::string> random_protocol_calls(const std::string& path, std::uint64_t seed) {
  FakeHost h;
  h.seed = seed;
  ProtocolRunner runner(h);
  runner.start(path);
  for (int i = 0; i < 200 && runner.status() == Status::Running; ++i) {
    if (i % 3 == 0) h.finish_cycle(i % 2 == 0 ? "right" : "left");
    runner.step(h.now);
    h.now += 0.1;
  }
  EXPECT_EQ(runner.status(), Status::Finished) << runner.error();
  return h.calls;
}

TEST_F(LuaProtocolTest, DeterministicForAGivenSeed) {
  const std::string path = protocol(
      "for i = 1, 6 do\n"
      "  bws.treadmill.set_speed(0.4 + math.random() * 0.8)\n"
      "  bws.wait.cycles(math.random(1, 3))\n"
      "  bws.capture.mark('level ' .. i .. ' at ' .. bws.clock.now())\n"
      "end\n");
  const auto a = random_protocol_calls(path, 42), b = random_protocol_calls(path, 42);
  EXPECT_EQ(a.size(), 12u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, random_protocol_calls(path, 43));
}

TEST_F(LuaProtocolTest, ANeverEndingProtocolKeepsRunning) {
  const std::string path = protocol("while true do bws.wait.seconds(1) end\n");
  ProtocolRunner runner(host);
  runner.start(path);
  EXPECT_EQ(run_steps(runner, host, 500), Status::Running);
  EXPECT_THROW(runner.start(path), Error);
}

}  // namespace
}  // namespace bws::test
