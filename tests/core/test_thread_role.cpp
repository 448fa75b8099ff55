// core/thread_role.hpp: workers step aside for the control thread, under
// SCHED_OTHER (nice) and, where this process may use it, SCHED_FIFO.
#include "core/thread_role.hpp"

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

}  // namespace
}  // namespace bws
