#pragma once
// Running a piece of a test in a forked child, for what would otherwise stay
// with the test process: real-time scheduling, locked memory.
#include <cstdio>
#include <pthread.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

namespace bws::test {

// Runs body() in a child and returns its int result (as the exit code, so
// 0..255), or 128 + the signal that ended it.
template <typename Body>
int in_child(Body body) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) _exit(body());
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Whether this process may use SCHED_FIFO (asked in a child, which keeps it).
inline bool sched_fifo_permitted() {
  return in_child([] {
           sched_param p{};
           p.sched_priority = 10;
           return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0 ? 0 : 1;
         }) == 0;
}

}  // namespace bws::test
