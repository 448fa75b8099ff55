#pragma once
// --rt-priority N, shared by the commands that run a session on the wall
// clock (`bws run --hw | --realtime`, `bws simulate --realtime`): the control
// thread's SCHED_FIFO priority, entered before the session's threads start so
// that they inherit it (docs/hardware.md, docs/faults.md "Loop").

#include <string>

#include "app/cli.hpp"

namespace bws::app {

// The priority to enter: --rt-priority N (1-98), 0 to keep the scheduling the
// process was started with; without the option, `default_priority`. A
// priority on a batch session (not `realtime`) is a usage error naming
// `realtime_flags`, the options that make one ("--realtime"): it runs as fast
// as possible, not on deadlines.
int real_time_priority(const Args& args, bool realtime, int default_priority, const char* realtime_flags);

// Enters `priority` (> 0) with memory locked, warning on stderr (as
// "bws COMMAND: warning: ...") where the machine refuses either, and returns
// the control thread's scheduling as the manifest records it; empty for a
// batch session. Prints nothing else: what a command's stdout begins with
// is its own (`bws simulate --console` starts with the socket's line).
std::string enter_session_scheduling(const std::string& command, int priority, bool realtime);

}  // namespace bws::app
