#include "app/real_time_option.hpp"

#include <cstdio>

#include "core/thread_role.hpp"

namespace bws::app {

int real_time_priority(const Args& args, bool realtime, int default_priority, const char* realtime_flags) {
  if (!args.has("rt-priority")) return default_priority;
  const std::string& command = args.command();
  const long n = args.integer("rt-priority");
  if (n < 0 || n > 98)
    throw UsageError(command + ": --rt-priority must be 0 (as started) or 1-98, got " + args.str("rt-priority"));
  if (n > 0 && !realtime)
    throw UsageError(command + ": --rt-priority " + args.str("rt-priority") + " goes with " + realtime_flags +
                     ": a batch session runs as fast as possible, not on deadlines");
  return static_cast<int>(n);
}

std::string enter_session_scheduling(const std::string& command, int priority, bool realtime) {
  if (priority > 0) {
    const RealTimeOutcome rt = enter_real_time(priority);
    if (!rt.fifo || !rt.memory_locked)
      std::fprintf(stderr, "bws %s: warning: the control thread runs %s; the loop's timing (docs/faults.md "
                           "\"Loop\") needs SCHED_FIFO with memory locked\n", command.c_str(), rt.description.c_str());
  }
  return realtime ? describe_scheduling() : "";
}

}  // namespace bws::app
