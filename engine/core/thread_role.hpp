#pragma once
// Worker threads (the LSTM estimator, the protocol script in real-time runs,
// the capture publisher and its fsync thread) yield the CPU to the control
// thread. Two cores carry the control loop, the workers and whatever else the
// machine runs, and a worker that
// competes at the control thread's own priority delays ticks: under
// SCHED_FIFO a 0.3 ms LSTM prediction at the same priority is a 0.3 ms late
// tick when both want the same core.
//
// A worker calls yield_to_control() on itself as it starts:
//   - when it inherited SCHED_FIFO or SCHED_RR (the process was started
//     real time: chrt, a systemd unit, bench_loop --fifo), it keeps the
//     policy `levels_below` priority levels under the inherited one (at
//     least the policy's minimum), so the control thread always preempts it
//     and it still preempts ordinary processes;
//   - under SCHED_OTHER it raises its own nice value by `nice_increment`
//     (per thread on Linux).
// Never fails a session: a refused change leaves the thread as it was.

#include <string>

namespace bws {

// The control thread of a session on the wall clock (`bws run --hw`,
// bench_loop --fifo): SCHED_FIFO at `priority` for the calling thread, which
// the threads it starts afterwards inherit (and then lower themselves with
// yield_to_control), and the process's memory locked so that no page of the
// loop is paged out. Call it before the session's threads start.
//   - The lock is taken only where it cannot fail later: with MCL_FUTURE a
//     process over RLIMIT_MEMLOCK would see its later allocations fail, so
//     without CAP_IPC_LOCK (root) and an unlimited RLIMIT_MEMLOCK the memory
//     stays unlocked and the description says why.
//   - Under AddressSanitizer the lock is MCL_ONFAULT: its terabytes of
//     reserved shadow memory cannot be faulted in up front.
// Never throws: a refusal leaves the scheduling as it was and says so.
struct RealTimeOutcome {
  bool fifo = false;           // the thread now runs SCHED_FIFO at `priority`
  bool memory_locked = false;  // mlockall took
  std::string description;     // "SCHED_FIFO 80, memory locked", or what was refused and why
};
RealTimeOutcome enter_real_time(int priority);

// The calling thread's scheduling in words: "SCHED_FIFO 80", "SCHED_OTHER nice 0".
std::string describe_scheduling();

struct WorkerPriority {
  int levels_below;    // real-time priority levels under the control thread
  int nice_increment;  // nice steps above the control thread otherwise
};

// The roles (docs/faults.md "Loop"): the estimator must deliver within the
// paper's 10 ms of a cycle end, so it sits just under the control thread;
// the protocol script must answer within the supervisor's script watchdog
// (50 ms by default) but does nothing in a tick's time; capture only has to
// stay within its 100 ms bound.
inline constexpr WorkerPriority kEstimatorPriority{5, 2};
inline constexpr WorkerPriority kScriptPriority{7, 3};
inline constexpr WorkerPriority kCapturePriority{10, 4};

// Returns a short description of what it did ("SCHED_FIFO 75", "nice 4",
// or why nothing changed), for logs and tests.
const char* yield_to_control(WorkerPriority priority);

}  // namespace bws
