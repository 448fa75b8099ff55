#include "core/thread_role.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace bws {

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
