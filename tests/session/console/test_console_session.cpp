// The console driving a real simulated session (batch, simulated clock): a
// test client on the real socket, acting at given session times from a
// driver that runs after the console in every sample. Everything is checked
// in session time and in the session's log, never against the wall clock.
#include "bws/console_event_t.hpp"
#include "bws/safety_state_t.hpp"
#include "bws/session_request_t.hpp"
#include "core/clock.hpp"
#include "hardware/sim/sim_rig.hpp"
#include "session/capture/log_reader.hpp"
#include "session/console/composite_driver.hpp"
#include "session/console/console_driver.hpp"
#include "session/console/wire.hpp"
#include "session/console/test_client.hpp"
#include "session/simulation/simulate.hpp"
#include "support/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <memory>
#include <sys/stat.h>

namespace bws::console {
namespace {

using ::testing::HasSubstr;

// The client's side of the session: actions at session times, pings every
// 100 ms of session time while `pinging`, every reply kept.
class Steer final : public session::SessionDriver {
 public:
  struct Action {
    double t_s;
    std::function<void(Steer&, session::SessionControl&)> run;
    bool done = false;
  };
  std::vector<Action> actions;
  std::unique_ptr<test::ConsoleClient> client;
  std::vector<std::string> replies;  // every line from the server but hello
  std::string hello;
  bool pinging = true;
  int64_t last_ping_us = -1;
  int64_t closed_us = -1;
  std::function<void(session::SessionControl&)> each_sample;

  void connect(const std::string& path) { client = std::make_unique<test::ConsoleClient>(path); }
  void eval(const std::string& chunk) { client->send("eval " + escape(chunk)); }
  void close_link(session::SessionControl& s) {
    client->close();
    closed_us = s.now_us();
    pinging = false;
  }

  void start(session::SessionControl&) override {}
  void on_sample(session::SessionControl& s) override {
    if (client)
      for (const std::string& l : client->lines()) (l.rfind("hello ", 0) == 0 ? hello : replies.emplace_back()) = l;
    for (Action& a : actions)
      if (!a.done && s.now_s() >= a.t_s - 1e-9) {
        a.done = true;
        a.run(*this, s);
      }
    if (client && pinging && (last_ping_us < 0 || s.now_us() - last_ping_us >= 100000)) {
      client->send("ping");
      last_ping_us = s.now_us();
    }
    if (each_sample) each_sample(s);
  }
  void on_cycle(session::SessionControl&, const kinematics::GaitCycle&, bool) override {}
  void on_safety(session::SessionControl&, const safety_state_t&) override {}
  bool finished() const override { return false; }
  void end(session::SessionControl&, const std::string&) override {}
};

struct SessionRun {
  std::string session_dir;
  std::vector<console_event_t> console;
  std::vector<safety_state_t> safety;
  std::vector<session_request_t> requests;
  std::string final_state;
};

// A healthy subject, constant BWS at r = 0.2, walking from 3 s; `duration_s` of session time.
// realtime: on the wall clock, with the console on its own thread (as `bws run --realtime`).
SessionRun run_session(const test::TempDir& dir, Steer& steer, double duration_s, const std::string& socket = "",
                       bool realtime = false) {
  session::SimulateOptions o;
  o.duration_s = duration_s;
  o.realtime = realtime;
  o.seed = 3;
  o.out_dir = (dir.path() / "sessions").string();
  session::LiftSessionOptions lift;
  lift.strategy = session::Strategy::ConstantBws;
  lift.support_ratio = 0.2;
  lift.make_plant = sim::make_sim_rig;
  o.lift = lift;
  ConsoleOptions co;
  co.socket_path = socket;
  co.subject.mass_kg = o.walker.body.mass_kg;
  co.subject.height_m = o.walker.body.height_m;
  co.own_thread = realtime;
  ConsoleDriver console(co);
  CompositeDriver both(console, steer);  // the console polls first, then the client acts
  o.driver = &both;
  SessionRun r;
  steer.each_sample = [&, inner = steer.each_sample](session::SessionControl& s) {
    if (inner) inner(s);
    r.final_state = supervisor::safe_state_name(s.lift()->safety_state());
  };
  SimClock sim_clock;
  SteadyClock wall_clock;
  Clock& clock = realtime ? static_cast<Clock&>(wall_clock) : static_cast<Clock&>(sim_clock);
  r.session_dir = session::run_simulation(o, clock, 1700000000).session_dir;
  capture::LogReader log(r.session_dir + "/events.lcmlog");
  capture::RawEvent ev;
  while (log.next(ev)) {
    if (ev.channel == channels::BWS_CONSOLE) {
      console_event_t m;
      EXPECT_TRUE(log.decode(ev, m));
      r.console.push_back(m);
    } else if (ev.channel == channels::BWS_SAFETY) {
      safety_state_t m;
      EXPECT_TRUE(log.decode(ev, m));
      r.safety.push_back(m);
    } else if (ev.channel == channels::BWS_REQUEST) {
      session_request_t m;
      EXPECT_TRUE(log.decode(ev, m));
      r.requests.push_back(m);
    }
  }
  return r;
}

std::string default_socket(session::SessionControl& s) { return s.session_dir() + "/console.sock"; }

const console_event_t* find_event(const SessionRun& r, int8_t kind, const std::string& text_part) {
  for (const console_event_t& e : r.console)
    if (e.kind == kind && e.text.find(text_part) != std::string::npos) return &e;
  return nullptr;
}

const safety_state_t* first_console_hold(const SessionRun& r) {
  for (const safety_state_t& s : r.safety)
    if (s.state == safety_state_t::STATE_HOLD && s.cause == safety_state_t::CAUSE_CONSOLE_LOST) return &s;
  return nullptr;
}

TEST(ConsoleSession, CommandsAreEvaluatedInTheSandboxRepliedAndLogged) {
  test::TempDir dir("bws-console-cmd");
  Steer steer;
  unsigned dir_mode = 0, sock_mode = 0;
  double tracking_gain = 0.0, feedforward = -1.0;
  steer.actions = {
      {0.5,
       [&](Steer& c, session::SessionControl& s) {
         struct stat st{};
         if (stat(s.session_dir().c_str(), &st) == 0) dir_mode = st.st_mode & 07777;
         if (stat(default_socket(s).c_str(), &st) == 0) sock_mode = st.st_mode & 07777;
         c.connect(default_socket(s));
       }},
      {4.0,
       [](Steer& c, session::SessionControl&) {
         c.eval("bws.lift.set_support_ratio(0.3)");
         c.eval("y = 41 +");  // unfinished: "more"
         c.eval("1");
         c.eval("= y");
         c.eval("nosuch()");
         c.eval("os.execute('true')");
         c.eval("bws.wait.seconds(1)");
         c.eval("bws.lift.set_support_ratio(5)");
         c.eval("bws.lift.set_gains{tracking_gain = 100}");
         c.eval("bws.lift.set_gains{tracking_gain = 30}");
         c.eval("print('a', 1) return bws.lift.status().mode");
         c.eval("bws.lift.set_gains{prediction_feedforward = 1.5}");
         c.eval("bws.lift.set_gains{prediction_feedforward = 0}");  // the classic constant BWS
       }},
      {4.5, [&](Steer& c, session::SessionControl& s) {
         tracking_gain = s.lift()->loop().controller().gains().tracking_gain;
         feedforward = s.lift()->loop().controller().gains().prediction_feedforward;
         c.client->send("quit");
         c.pinging = false;
       }},
  };
  const SessionRun r = run_session(dir, steer, 7.0);

  EXPECT_EQ(dir_mode, 0700u) << "the session folder holding the socket is owner-only";
  EXPECT_EQ(sock_mode, 0600u);
  EXPECT_EQ(steer.hello, "hello bws-console 1 " + r.session_dir);
  const double r_max = 0.87374399301005;  // harness force_max_n over the default walker's body weight
  ASSERT_EQ(steer.replies.size(), 14u);  // 13 evals (one "more") and the quit's bye
  EXPECT_EQ(steer.replies[0], "ok 0.3\tfalse");
  EXPECT_EQ(steer.replies[1], "more");
  EXPECT_EQ(steer.replies[2], "ok ");
  EXPECT_EQ(steer.replies[3], "ok 42");
  EXPECT_EQ(steer.replies[4], "error console:1: attempt to call a nil value (global 'nosuch')");
  EXPECT_EQ(steer.replies[5], "error console:1: attempt to index a nil value (global 'os')");
  EXPECT_EQ(steer.replies[6], "error console:1: bws.wait.seconds is not available in the console (a console command "
                              "runs at once; waiting and callbacks are for protocols)");
  EXPECT_THAT(steer.replies[7], HasSubstr("\ttrue"));
  EXPECT_NEAR(std::stod(steer.replies[7].substr(3)), r_max, 1e-6);
  EXPECT_EQ(steer.replies[8], "ok false\ttracking_gain 100 1/s is outside the allowed [5, 40] 1/s");
  EXPECT_EQ(steer.replies[9], "ok true");
  EXPECT_EQ(steer.replies[10], "ok a\t1\\nconstant");
  EXPECT_EQ(steer.replies[11], "ok false\tprediction_feedforward 1.5 is outside the allowed [0, 1]");
  EXPECT_EQ(steer.replies[12], "ok true");
  EXPECT_EQ(steer.replies[13], "bye goodbye");
  EXPECT_DOUBLE_EQ(tracking_gain, 30.0) << "the accepted gain reached the controller";
  EXPECT_EQ(feedforward, 0.0) << "the classic law, asked for live";

  // Captured: every command and its reply, in order.
  const console_event_t* cmd = find_event(r, console_event_t::KIND_COMMAND, "bws.lift.set_support_ratio(0.3)");
  ASSERT_NE(cmd, nullptr);
  EXPECT_NEAR(static_cast<double>(cmd->utime) * 1e-6, 4.01, 0.011);
  ASSERT_NE(find_event(r, console_event_t::KIND_CONNECT, "client connected on " + r.session_dir + "/console.sock"), nullptr);
  ASSERT_NE(find_event(r, console_event_t::KIND_REPLY, "0.3\tfalse"), nullptr);
  ASSERT_NE(find_event(r, console_event_t::KIND_COMMAND, "y = 41 +\n1"), nullptr) << "an unfinished chunk is logged whole";
  ASSERT_NE(find_event(r, console_event_t::KIND_ERROR, "console:1: attempt to index a nil value (global 'os')"), nullptr);
  ASSERT_NE(find_event(r, console_event_t::KIND_DISCONNECT, "client quit during a console-commanded motion"), nullptr);
  int commands = 0, answers = 0;
  for (const console_event_t& e : r.console) {
    commands += e.kind == console_event_t::KIND_COMMAND;
    answers += e.kind == console_event_t::KIND_REPLY || e.kind == console_event_t::KIND_ERROR;
  }
  EXPECT_EQ(commands, 12);
  EXPECT_EQ(answers, 12);

  // The request went through the session like a protocol's (BWS_REQUEST), the
  // out-of-envelope one was clipped and reported on BWS_SAFETY.
  bool requested_03 = false;
  for (const session_request_t& q : r.requests) requested_03 |= std::abs(q.support_ratio - 0.3) < 1e-12;
  EXPECT_TRUE(requested_03);
  bool clip_reported = false, refused_reported = false;
  for (const safety_state_t& s : r.safety) {
    clip_reported |= s.text.find("console request clipped: bws.lift.set_support_ratio 5 -> 0.8737 (harness "
                                 "force_max_n") != std::string::npos;
    refused_reported |= s.text.find("console request refused: bws.lift.set_gains (tracking_gain 100 1/s is outside "
                                    "the allowed [5, 40] 1/s)") != std::string::npos;
  }
  EXPECT_TRUE(clip_reported);
  EXPECT_TRUE(refused_reported);
  EXPECT_EQ(first_console_hold(r), nullptr) << "a quit is not a lost link";
  EXPECT_EQ(r.final_state, "normal");
}

// A closed socket while a console-commanded motion runs: hold, CAUSE_CONSOLE_LOST.
TEST(ConsoleSession, LinkClosedDuringConsoleMotionHoldsTheLift) {
  test::TempDir dir("bws-console-lost");
  Steer steer;
  steer.actions = {
      {0.5, [](Steer& c, session::SessionControl& s) { c.connect(default_socket(s)); }},
      {4.0, [](Steer& c, session::SessionControl&) { c.eval("bws.lift.set_support_ratio(0.35)"); }},
      {4.5, [](Steer& c, session::SessionControl& s) { c.close_link(s); }},
  };
  const SessionRun r = run_session(dir, steer, 6.0);
  const safety_state_t* hold = first_console_hold(r);
  ASSERT_NE(hold, nullptr) << "no hold with CAUSE_CONSOLE_LOST";
  // The close is seen at the next 100 Hz poll (10 ticks at 1 kHz), the
  // supervisor holds at the tick after it: within 11 ticks, 12 stated.
  std::printf("hold %lld us after the close\n", static_cast<long long>(hold->utime - steer.closed_us));
  EXPECT_GE(hold->utime, steer.closed_us);
  EXPECT_LE(hold->utime - steer.closed_us, 12000);
  const console_event_t* lost =
      find_event(r, console_event_t::KIND_LINK_LOST, "console link closed during a console-commanded motion "
                                                     "(support_ratio): the client closed the connection; the lift "
                                                     "holds (CAUSE_CONSOLE_LOST)");
  ASSERT_NE(lost, nullptr);
  EXPECT_EQ(r.final_state, "hold");
}

// No heartbeat for watchdogs.console_timeout_s (0.5 s) during console motion: hold.
TEST(ConsoleSession, SilentLinkDuringConsoleMotionHoldsAfterTheTimeout) {
  test::TempDir dir("bws-console-silent");
  Steer steer;
  steer.actions = {
      {0.5, [](Steer& c, session::SessionControl& s) { c.connect(default_socket(s)); }},
      {4.0, [](Steer& c, session::SessionControl&) { c.eval("bws.treadmill.set_speed(1.2, 0.5)"); }},
      {4.2, [](Steer& c, session::SessionControl&) { c.pinging = false; }},  // connected, but silent
  };
  const SessionRun r = run_session(dir, steer, 6.0);
  const safety_state_t* hold = first_console_hold(r);
  ASSERT_NE(hold, nullptr);
  // The last ping is taken at the next poll (+10 ms); the supervisor holds
  // once it is older than 0.5 s: 510-512 ms after it was sent.
  const int64_t after = hold->utime - steer.last_ping_us;
  std::printf("hold %lld us after the last ping\n", static_cast<long long>(after));
  EXPECT_GE(after, 500000);
  EXPECT_LE(after, 512000);
  ASSERT_NE(find_event(r, console_event_t::KIND_LINK_LOST, "no console heartbeat for"), nullptr);
  EXPECT_EQ(r.final_state, "hold");
}

// A disconnect with no console motion running is just a disconnect.
TEST(ConsoleSession, DisconnectWithoutConsoleMotionDoesNotHold) {
  test::TempDir dir("bws-console-idle");
  Steer steer;
  const std::string socket = (dir.path() / "c.sock").string();  // an explicit path in an owner-only dir
  steer.actions = {
      {0.5, [&](Steer& c, session::SessionControl&) { c.connect(socket); }},
      {4.0, [](Steer& c, session::SessionControl&) { c.eval("bws.lift.status().safety_state"); }},
      {4.5, [](Steer& c, session::SessionControl& s) { c.close_link(s); }},
  };
  const SessionRun r = run_session(dir, steer, 6.0, socket);
  ASSERT_EQ(steer.replies.size(), 1u);
  EXPECT_EQ(steer.replies[0], "ok normal");
  EXPECT_EQ(first_console_hold(r), nullptr);
  EXPECT_EQ(find_event(r, console_event_t::KIND_LINK_LOST, ""), nullptr);
  ASSERT_NE(find_event(r, console_event_t::KIND_DISCONNECT, "the client closed the connection"), nullptr);
  EXPECT_EQ(r.final_state, "normal");
}

// In real time the console evaluates on its own thread: the session ticks on
// while a command runs (its own reading of the session clock moves), a
// command that runs to its instruction budget holds up no tick, and replies
// still come in order, continuation lines included. Checked in session time
// and in the log; the wall clock only paces the run.
TEST(ConsoleSession, OnItsOwnThreadACommandRunsWhileTheSessionTicks) {
  test::TempDir dir("bws-console-thread");
  Steer steer;
  steer.actions = {
      {0.5, [](Steer& c, session::SessionControl& s) { c.connect(default_socket(s)); }},
      {1.0,
       [](Steer& c, session::SessionControl&) {
         c.eval("t0 = bws.clock.now() for i = 1, 3000000 do end return bws.clock.now() - t0");
         c.eval("y = 41 +");
         c.eval("1");
         c.eval("while true do end");
         c.eval("= y");
       }},
      {2.5, [](Steer& c, session::SessionControl&) {
         c.client->send("quit");
         c.pinging = false;
       }},
  };
  const SessionRun r = run_session(dir, steer, 3.5, "", true);

  ASSERT_EQ(steer.replies.size(), 6u) << ::testing::PrintToString(steer.replies);
  ASSERT_EQ(steer.replies[0].rfind("ok ", 0), 0u) << steer.replies[0];
  // On the session thread this is exactly 0: nothing ticks inside a command.
  EXPECT_GT(std::stod(steer.replies[0].substr(3)), 0.0) << steer.replies[0];
  EXPECT_EQ(steer.replies[1], "more");
  EXPECT_EQ(steer.replies[2], "ok ");
  EXPECT_EQ(steer.replies[3], "error console:1: instruction budget of 4000000 exceeded");
  EXPECT_EQ(steer.replies[4], "ok 42");
  const console_event_t* loop = find_event(r, console_event_t::KIND_COMMAND, "while true do end");
  ASSERT_NE(loop, nullptr);
  EXPECT_NE(find_event(r, console_event_t::KIND_COMMAND, "y = 41 +\n1"), nullptr);
  EXPECT_NE(find_event(r, console_event_t::KIND_ERROR, "instruction budget of 4000000 exceeded"), nullptr);
  EXPECT_EQ(r.final_state, "normal");
}

}  // namespace
}  // namespace bws::console
