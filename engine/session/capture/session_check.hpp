#pragma once
// Session folders as a user looks at them afterwards: the list of sessions in
// a folder (`bws sessions list`), and a check that one session is still what
// was recorded (`bws sessions verify`). docs/capture.md says what is checked.
//
// Inputs : folders written by SessionWriter (manifest.json, events.lcmlog, csv/).
// Outputs: summaries and verification results; nothing is written.
// Errors : list_sessions throws bws::Error when DIR itself cannot be read;
//          everything wrong inside a session is a result line, never a throw.

#include <cstdint>
#include <string>
#include <vector>

namespace bws {
namespace capture {

struct SessionSummary {
  std::string folder;  // DIR/<name>
  std::string error;   // non-empty: no readable manifest, and why; other fields empty
  std::string id, kind, start_utc, outcome, subject;  // subject: pseudonym, "" if none
  double duration_s = -1;  // last_utime - first_utime; < 0 unknown (no events)
  int64_t events = 0;
};

// One entry per sub-folder of dir: readable ones sorted by start (then id),
// unreadable ones after them, by folder name.
std::vector<SessionSummary> list_sessions(const std::string& dir);

struct VerifyResult {
  std::vector<std::string> failures;  // any -> the session does not verify
  std::vector<std::string> warnings;  // e.g. a hashed input file no longer present
  std::vector<std::string> notes;     // e.g. events on channels bws does not know
  int64_t events = 0;                 // events read from the log
  int channels = 0;                   // channels in the log
  bool ok() const { return failures.empty(); }
};

// A session folder: log readable without issues and every event decodes;
// manifest consistent with the log (per-channel counts and types, event count,
// first/last utime); CSV headers and row counts; recorded input-file hashes.
// A path to a plain file is taken as a bare LCM log: only the log is checked.
VerifyResult verify_session(const std::string& path);

}  // namespace capture
}  // namespace bws
