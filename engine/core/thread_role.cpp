#include "core/thread_role.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
#define BWS_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BWS_UNDER_ASAN 1
#endif
#endif

namespace bws {

namespace {

// Locks the process's memory where a later allocation cannot fail because of
// it (thread_role.hpp); "" when locked, else why not.
std::string lock_memory() {
  rlimit limit{};
  if (geteuid() != 0 && (getrlimit(RLIMIT_MEMLOCK, &limit) != 0 || limit.rlim_cur != RLIM_INFINITY))
    return "memory not locked (RLIMIT_MEMLOCK is " + std::to_string(limit.rlim_cur / 1024) +
           " KiB and this process is not root; raise memlock in limits.conf or the systemd unit)";
#if defined(BWS_UNDER_ASAN)
  const int flags = MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT;
#else
  const int flags = MCL_CURRENT | MCL_FUTURE;
#endif
  if (mlockall(flags) != 0) return std::string("memory not locked (mlockall: ") + std::strerror(errno) + ")";
  return "";
}

}  // namespace

std::string describe_scheduling() {
  int policy = SCHED_OTHER;
  sched_param param{};
  if (pthread_getschedparam(pthread_self(), &policy, &param) != 0) return "unknown (policy unreadable)";
  if (policy == SCHED_FIFO || policy == SCHED_RR)
    return std::string(policy == SCHED_FIFO ? "SCHED_FIFO " : "SCHED_RR ") + std::to_string(param.sched_priority);
  errno = 0;
  const int nice = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
  return std::string(policy == SCHED_BATCH ? "SCHED_BATCH" : policy == SCHED_IDLE ? "SCHED_IDLE" : "SCHED_OTHER") +
         (errno == 0 ? " nice " + std::to_string(nice) : "");
}

RealTimeOutcome enter_real_time(int priority) {
  RealTimeOutcome out;
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc != 0) {
    // Memory is not locked either: without SCHED_FIFO the session is not a
    // real-time one, and locking alone only costs the machine RAM.
    out.description = describe_scheduling() + " (SCHED_FIFO " + std::to_string(priority) + " refused: " +
                      std::strerror(rc) + "; grant CAP_SYS_NICE or an rtprio limit, or start it under chrt)";
    return out;
  }
  out.fifo = true;
  const std::string not_locked = lock_memory();
  out.memory_locked = not_locked.empty();
  out.description = "SCHED_FIFO " + std::to_string(priority) + ", " + (out.memory_locked ? "memory locked" : not_locked);
  return out;
}

const char* yield_to_control(WorkerPriority priority) {
  thread_local char what[48];
  int policy = SCHED_OTHER;
  sched_param param{};
  if (pthread_getschedparam(pthread_self(), &policy, &param) != 0) return "unchanged (policy unreadable)";
  if (policy == SCHED_FIFO || policy == SCHED_RR) {
    param.sched_priority = std::max(sched_get_priority_min(policy), param.sched_priority - priority.levels_below);
    if (pthread_setschedparam(pthread_self(), policy, &param) != 0) return "unchanged (priority refused)";
    std::snprintf(what, sizeof what, "%s %d", policy == SCHED_FIFO ? "SCHED_FIFO" : "SCHED_RR", param.sched_priority);
    return what;
  }
  // setpriority(PRIO_PROCESS, tid) is this thread's nice value on Linux.
  const id_t tid = static_cast<id_t>(syscall(SYS_gettid));
  errno = 0;
  const int now = getpriority(PRIO_PROCESS, tid);
  if (errno != 0) return "unchanged (nice unreadable)";
  const int want = std::min(19, now + priority.nice_increment);
  if (setpriority(PRIO_PROCESS, tid, want) != 0) return "unchanged (nice refused)";
  std::snprintf(what, sizeof what, "nice %d", want);
  return what;
}

}  // namespace bws
