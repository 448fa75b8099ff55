// core/thread_role.hpp: workers step aside for the control thread, under
// SCHED_OTHER (nice) and, where this process may use it, SCHED_FIFO.
#include "core/thread_role.hpp"
#include "support/child_process.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <pthread.h>
#include <sched.h>
#include <string>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <thread>
#include <unistd.h>

namespace bws {
namespace {

int own_nice() {
  errno = 0;
  return getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
}

TEST(ThreadRole, UnderSchedOtherAWorkerRaisesItsOwnNiceOnly) {
  const int control_before = own_nice();
  int worker_before = 0, worker_after = 0;
  std::string what;
  std::thread worker([&] {
    worker_before = own_nice();
    what = yield_to_control(kCapturePriority);
    worker_after = own_nice();
  });
  worker.join();
  EXPECT_EQ(worker_before, control_before);
  EXPECT_EQ(worker_after, std::min(19, control_before + kCapturePriority.nice_increment));
  EXPECT_EQ(what, "nice " + std::to_string(worker_after));
  EXPECT_EQ(own_nice(), control_before) << "the calling (control) thread is untouched";
}

TEST(ThreadRole, UnderSchedFifoAWorkerSitsBelowTheControlThread) {
  sched_param p{};
  p.sched_priority = 80;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) != 0)
    GTEST_SKIP() << "SCHED_FIFO not permitted here; the real-time branch is not exercised";
  int policy = 0;
  sched_param got{};
  std::string est, cap;
  std::thread estimator([&] { est = yield_to_control(kEstimatorPriority); });
  estimator.join();
  std::thread capture([&] {
    cap = yield_to_control(kCapturePriority);
    pthread_getschedparam(pthread_self(), &policy, &got);
  });
  capture.join();
  sched_param normal{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);  // back before any other test runs
  EXPECT_EQ(est, "SCHED_FIFO 75");
  EXPECT_EQ(cap, "SCHED_FIFO 70");
  EXPECT_EQ(policy, SCHED_FIFO);
  EXPECT_EQ(got.sched_priority, 70);
}

// In child processes (support/child_process.hpp): the scheduling and the
// memory lock stay with whoever took them, and this test binary goes on as it was.
using test::in_child;

TEST(ThreadRole, DescribesTheSchedulingOfTheCallingThread) {
  EXPECT_EQ(describe_scheduling(), "SCHED_OTHER nice " + std::to_string(own_nice()));
}

TEST(ThreadRole, EnteringRealTimeSetsFifoAndLocksMemoryAndThreadsStartedLaterInheritIt) {
  if (!test::sched_fifo_permitted()) GTEST_SKIP() << "SCHED_FIFO not permitted here; the real-time entry is not exercised";
  const int code = in_child([] {
    const RealTimeOutcome rt = enter_real_time(42);
    if (!rt.fifo) return 10;
    // Root, or an unlimited RLIMIT_MEMLOCK: the lock must take.
    rlimit limit{};
    getrlimit(RLIMIT_MEMLOCK, &limit);
    const bool may_lock = geteuid() == 0 || limit.rlim_cur == RLIM_INFINITY;
    if (may_lock && (!rt.memory_locked || rt.description != "SCHED_FIFO 42, memory locked")) return 11;
    if (!may_lock && rt.description.find("memory not locked (RLIMIT_MEMLOCK") == std::string::npos) return 12;
    if (describe_scheduling() != "SCHED_FIFO 42") return 13;
    std::string worker;
    std::thread t([&] { worker = describe_scheduling(); });
    t.join();
    return worker == "SCHED_FIFO 42" ? 0 : 14;
  });
  EXPECT_EQ(code, 0) << "10: not FIFO, 11: memory not locked as root, 12: the reason missing, 13: the thread's "
                        "policy, 14: a later thread did not inherit it";
}

TEST(ThreadRole, ARefusedPriorityLeavesTheSchedulingAndSaysWhy) {
  const int code = in_child([] {
    const std::string before = describe_scheduling();
    const RealTimeOutcome rt = enter_real_time(1000);  // no such SCHED_FIFO priority
    if (rt.fifo || rt.memory_locked) return 10;
    if (rt.description != before + " (SCHED_FIFO 1000 refused: Invalid argument; grant CAP_SYS_NICE or an rtprio "
                                     "limit, or start it under chrt)")
      return 11;
    return describe_scheduling() == before ? 0 : 12;
  });
  EXPECT_EQ(code, 0) << "10: it claims success, 11: the description, 12: the scheduling changed";
}

}  // namespace
}  // namespace bws
