// The protocol script's own thread (ScriptThread) and its way into the
// session (GatedHost under the SessionGate): jobs in order, the heartbeat's
// busy-since time, the waits and their limits, a job left running at stop,
// every call under the gate, nothing reached after close. Waits here are
// "has not happened yet" checks and bounded joins; nothing asserts a duration.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "bindings/lua_test_support.hpp"
#include "session/control/session_gate.hpp"
#include "session/protocol/gated_host.hpp"
#include "session/protocol/script_thread.hpp"

namespace bws::session {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A latch a job can wait on; shared, so it outlives a detached thread.
struct Latch {
  std::mutex m;
  std::condition_variable cv;
  bool open = false;
  bool entered = false;  // the job has started waiting
  void release() {
    std::lock_guard<std::mutex> l(m);
    open = true;
    cv.notify_all();
  }
  void wait() {
    std::unique_lock<std::mutex> l(m);
    entered = true;
    cv.notify_all();
    cv.wait(l, [&] { return open; });
  }
  void wait_entered() {
    std::unique_lock<std::mutex> l(m);
    cv.wait(l, [&] { return entered; });
  }
};

ScriptJob step(int64_t posted_us, double now_s = 0.0) {
  ScriptJob j;
  j.kind = ScriptJob::Kind::Step;
  j.posted_us = posted_us;
  j.now_s = now_s;
  return j;
}

TEST(ScriptThread, RunsItsJobsInOrderAndWaitIdleReturnsWhenAllHaveRun) {
  control::SessionGate gate;
  std::vector<int64_t> seen;  // written by the script thread, read after wait_idle
  ScriptThread t([&](const ScriptJob& j) { seen.push_back(j.posted_us); });
  std::lock_guard<control::SessionGate> session(gate);
  for (int64_t k = 1; k <= 5; ++k) ASSERT_TRUE(t.post(step(k * 10000)));
  EXPECT_TRUE(t.wait_idle(gate, 60.0));
  EXPECT_THAT(seen, ElementsAre(10000, 20000, 30000, 40000, 50000));
  EXPECT_EQ(t.busy_since_us(), -1);
  EXPECT_EQ(t.running_for_s(), 0.0);
}

TEST(ScriptThread, BusySinceIsThePostingTimeOfTheOldestJobNotDone) {
  auto latch = std::make_shared<Latch>();
  ScriptThread t([latch](const ScriptJob& j) {
    if (j.posted_us == 1000) latch->wait();
  });
  ASSERT_TRUE(t.post(step(1000)));
  ASSERT_TRUE(t.post(step(2000)));
  latch->wait_entered();
  // The heartbeat the session gives the supervisor stays at the stuck job's time.
  EXPECT_EQ(t.busy_since_us(), 1000);
  EXPECT_GE(t.running_for_s(), 0.0);
  latch->release();
  control::SessionGate gate;
  std::lock_guard<control::SessionGate> session(gate);
  EXPECT_TRUE(t.wait_idle(gate, 60.0));
  EXPECT_EQ(t.busy_since_us(), -1);
}

TEST(ScriptThread, WaitIdleLetsGoOfTheGateForTheJobAndGivesUpAtItsLimit) {
  control::SessionGate gate;
  auto latch = std::make_shared<Latch>();
  std::atomic<bool> got_gate{false};
  ScriptThread t([&, latch](const ScriptJob&) {
    {
      std::lock_guard<control::SessionGate> g(gate);  // as a GatedHost call does
      got_gate = true;
    }
    latch->wait();
  });
  std::lock_guard<control::SessionGate> session(gate);
  ASSERT_TRUE(t.post(step(0)));
  // The job gets the gate while the session waits, then never finishes.
  EXPECT_FALSE(t.wait_idle(gate, 0.2));
  EXPECT_TRUE(got_gate);
  EXPECT_EQ(t.busy_since_us(), 0);
  latch->release();
  EXPECT_TRUE(t.wait_idle(gate, 60.0));
}

TEST(ScriptThread, PostRefusesAJobWhenEverySlotIsTaken) {
  auto latch = std::make_shared<Latch>();
  ScriptThread t([latch](const ScriptJob&) { latch->wait(); }, 2);
  EXPECT_TRUE(t.post(step(1)));
  EXPECT_TRUE(t.post(step(2)));
  EXPECT_FALSE(t.post(step(3)));
  latch->release();
  EXPECT_TRUE(t.stop(60.0));
  EXPECT_FALSE(t.post(step(4)));  // stopped
}

TEST(ScriptThread, AJobStillRunningAtStopIsLeftToFinishOnItsOwn) {
  auto latch = std::make_shared<Latch>();
  auto finished = std::make_shared<std::atomic<int>>(0);
  auto t = std::make_unique<ScriptThread>([latch, finished](const ScriptJob&) {
    latch->wait();
    ++*finished;
  });
  ASSERT_TRUE(t->post(step(0)));
  ASSERT_TRUE(t->post(step(1)));  // dropped at stop
  latch->wait_entered();
  EXPECT_FALSE(t->stop(0.1));
  EXPECT_TRUE(t->abandoned());
  t.reset();  // the session is gone; the detached thread keeps its own state
  latch->release();
  for (int i = 0; i < 6000 && finished->load() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(finished->load(), 1);
}

// ---------------------------------------------------------------- GatedHost

TEST(GatedHost, ACallWaitsWhileTheSessionHoldsTheGate) {
  test::FakeHost inner;
  inner.now = 12.5;
  control::SessionGate gate;
  GatedHost host(inner, gate);
  std::atomic<bool> returned{false};
  double seen = 0.0;
  gate.lock();  // the session is in a tick
  std::thread script([&] {
    seen = host.now_s();
    returned = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(returned) << "a call went through while the session held the gate";
  gate.unlock();  // the session waits for its next tick
  script.join();
  EXPECT_TRUE(returned);
  EXPECT_EQ(seen, 12.5);
}

TEST(SessionGate, HeldHereIsTrueOnlyOnTheThreadHoldingIt) {
  control::SessionGate gate;
  EXPECT_FALSE(gate.held_here());
  gate.lock();
  EXPECT_TRUE(gate.held_here());
  bool elsewhere = true;
  std::thread other([&] { elsewhere = gate.held_here(); });
  other.join();
  EXPECT_FALSE(elsewhere);
  {
    control::SessionGate::Released waiting(gate);
    EXPECT_FALSE(gate.held_here());
  }
  EXPECT_TRUE(gate.held_here());
  gate.unlock();
  EXPECT_FALSE(gate.held_here());
}

TEST(GatedHost, OnTheThreadHoldingTheGateACallGoesStraightThrough) {
  // A batch run steps its script on the session thread, which holds the gate:
  // taking it again would deadlock.
  test::FakeHost inner;
  control::SessionGate gate;
  GatedHost host(inner, gate);
  std::lock_guard<control::SessionGate> session(gate);
  host.mark("between ticks");
  bool ran = false;
  EXPECT_TRUE(host.with_gate([&] { ran = true; }));
  EXPECT_TRUE(ran);
  EXPECT_THAT(inner.calls, ElementsAre("mark between ticks"));
}

TEST(GatedHost, AProtocolThroughTheGateMakesTheSameCallsAsWithout) {
  test::TempDir dir("bws-gated");
  const std::string path = test::write_file(
      dir.path() / "protocols" / "p.lua",
      "bws.protocol.phase('warmup')\n"
      "bws.treadmill.set_speed(0.8, 0.2)\n"
      "bws.capture.start('baseline')\n"
      "bws.lift.set_mode('blend')\n"
      "bws.lift.set_beta(0.5)\n"
      "bws.lift.set_support_ratio(0.9)\n"
      "bws.lift.set_height_offset(0.01)\n"
      "bws.capture.mark('m')\n"
      "bws.capture.annotate('a')\n"
      "print(bws.clock.now(), bws.session.info().seed, bws.subject.info().pseudonym, #bws.imu.list(),\n"
      "      bws.kinematics.angles().hip_flexion_r, bws.kinematics.cycles_completed(), bws.estimator.model(),\n"
      "      bws.estimator.prediction().cycle_index, bws.lift.mode(), bws.lift.gains(), bws.treadmill.speed())\n"
      "bws.lift.set_gains({tracking_gain = 1})\n"
      "bws.protocol.log('l')\n"
      "bws.estimator.swap_model('other.bwsm')\n"
      "bws.capture.stop()\n");
  auto run = [&](lua::ScriptHost& host) {
    lua::ProtocolRunner runner(host);
    runner.start(path);
    runner.step(0.0);
    return std::make_pair(runner.status(), runner.error());
  };
  test::FakeHost direct, behind;
  const auto a = run(direct);
  control::SessionGate gate;
  GatedHost gated(behind, gate);
  const auto b = run(gated);
  ASSERT_EQ(a.first, lua::ProtocolRunner::Status::Finished) << a.second;
  EXPECT_EQ(b, a);
  EXPECT_EQ(behind.calls, direct.calls);
  EXPECT_EQ(behind.clips, direct.clips);
  EXPECT_FALSE(direct.calls.empty());
}

TEST(GatedHost, AModelSwapReadsTheFileOutsideTheGateAndHandsItOverInside) {
  // The session holds the gate (it is working); a script thread swaps the
  // model. Reading the file (milliseconds) must not wait for the session,
  // and must not make the session wait: it runs while the gate is held; only
  // the hand-over waits for the gate.
  test::FakeHost inner;
  control::SessionGate gate;
  std::atomic<bool> read{false};
  GatedHost host(inner, gate, [&](const std::string& path) {
    EXPECT_EQ(path, "m.bwsm");
    read = true;
    return std::make_unique<lua::PreparedModel>();
  });
  gate.lock();
  std::thread script([&] { host.swap_model("m.bwsm"); });
  for (int i = 0; i < 5000 && !read; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_TRUE(read.load());
  EXPECT_TRUE(inner.calls.empty());  // the hand-over waits for the gate
  gate.unlock();
  script.join();
  EXPECT_THAT(inner.calls, ElementsAre("swap_model m.bwsm"));  // FakeHost takes a prepared model by path

  // A file that does not read is the script's error, and nothing reaches the session.
  test::FakeHost untouched;
  GatedHost failing(untouched, gate, [](const std::string& path) -> std::unique_ptr<lua::PreparedModel> {
    throw Error(path + ": cannot open model file");
  });
  try {
    failing.swap_model("missing.bwsm");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "missing.bwsm: cannot open model file");
  }
  EXPECT_TRUE(untouched.calls.empty());
}

TEST(GatedHost, AfterCloseEveryCallIsAScriptErrorAndNothingReachesTheSession) {
  test::FakeHost inner;
  control::SessionGate gate;
  GatedHost host(inner, gate);
  {
    std::lock_guard<control::SessionGate> session(gate);
    host.close("stalled in a library call");
    host.close("the session has ended");  // the first reason stays
  }
  EXPECT_TRUE(host.closed());
  try {
    host.mark("late");
    FAIL() << "a closed host forwarded a call";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "the script was stopped: stalled in a library call");
  }
  bool ran = false;
  EXPECT_FALSE(host.with_gate([&] { ran = true; }));
  EXPECT_FALSE(ran);
  // Even with the gate held by someone else (or gone), a closed host never waits for it.
  gate.lock();
  EXPECT_THROW(host.now_s(), Error);
  gate.unlock();
  EXPECT_TRUE(inner.calls.empty());
}

}  // namespace
}  // namespace bws::session
