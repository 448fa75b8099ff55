#pragma once
// Helpers shared by the capture hardening tests: read a session folder back
// the way a user's tools would after a crash or a full disk (LogReader over
// the log, the manifest as complete JSON), and spawn the real `bws` binary.
#include <fcntl.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "session/capture/log_reader.hpp"

namespace bws_capture_test {

namespace fs = std::filesystem;

// What a LogReader pass over a log found.
struct LogCheck {
  int64_t events = 0;
  int64_t last_utime = -1;     // timestamp of the last complete event (session utime)
  int truncated = 0;           // "truncated event" issues (a torn tail: allowed once, last)
  std::vector<std::string> other_issues;  // anything else: corruption, undecodable events
};

inline LogCheck check_log(const fs::path& log) {
  LogCheck c;
  bws::capture::LogReader r(log.string());
  bws::capture::AllMessages msgs;
  bws::capture::RawEvent ev;
  while (r.next(ev)) {
    if (ev.channel_index >= 0) r.visit(ev, msgs, [](const auto&) {});  // decode failures become issues
  }
  c.events = r.events();
  c.last_utime = r.last_timestamp();
  for (const auto& issue : r.issues()) {
    if (issue.text.find(": truncated event at byte offset ") != std::string::npos) ++c.truncated;
    else c.other_issues.push_back(issue.text);
  }
  for (const auto& note : r.notes()) c.other_issues.push_back(note);  // bws writes no unknown channels
  return c;
}

inline std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Parses the whole file; throws nlohmann::json::parse_error if it is not one
// complete JSON document (a torn or half-written manifest).
inline nlohmann::json read_manifest(const fs::path& p) { return nlohmann::json::parse(slurp(p)); }

// The one session folder under out (bws names it), or "" if none yet.
inline fs::path session_folder(const fs::path& out) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out, ec))
    if (e.is_directory()) return e.path();
  return {};
}

// Runs argv with stdout and stderr to files; returns the pid. fifo_priority
// > 0: the child runs under SCHED_FIFO at that priority (as a clinical
// real-time session would), which the caller must have checked is allowed.
inline pid_t spawn(const std::vector<std::string>& argv, const fs::path& out_file, const fs::path& err_file,
                   int fifo_priority = 0) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  if (fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = fifo_priority;
    if (::sched_setscheduler(0, SCHED_FIFO, &sp) != 0) ::_exit(125);
  }
  const int o = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int e = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (o < 0 || e < 0) ::_exit(126);
  ::dup2(o, 1);
  ::dup2(e, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  ::execv(args[0], args.data());
  ::_exit(127);
}

}  // namespace bws_capture_test
