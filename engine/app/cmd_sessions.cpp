// bws sessions / bws export: recorded sessions read back (docs/capture.md).
//   bws sessions list [DIR]            one line per session folder, by start time
//   bws sessions verify SESSION...     log, manifest, CSV and input-file hashes agree
//   bws export SESSION --csv [--out DIR] | --mot [--out FILE]
// verify exits 0 when every SESSION verifies, 1 otherwise (one line per
// problem, each naming the session). export regenerates from the LOG, not from
// csv/, and exits 1 when the log had damage (what could be read is written).
#include "app/cli.hpp"
#include "core/strict_json.hpp"
#include "app/commands.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "session/capture/log_export.hpp"
#include "session/capture/session_check.hpp"

#include <iterator>
#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace bws::app {
namespace {

namespace fs = std::filesystem;

// list and verify take a variable number of positionals (count_positionals);
// neither has an option that takes a value.

int list(const std::vector<std::string>& argv) {
  const bool given = count_positionals(argv) > 0;
  const Args args("sessions list",
                  "One line per session folder in DIR (default ./sessions), sorted by start time: id, kind,\n"
                  "start (UTC), duration (session time), outcome, subject pseudonym, events. Folders without a\n"
                  "readable manifest are listed after them with the reason.",
                  {}, given ? std::vector<std::string>{"DIR"} : std::vector<std::string>{}, argv);
  if (args.print_help_if_requested()) return 0;
  const std::string dir = given ? args.positional(0) : "sessions";
  const auto sessions = capture::list_sessions(dir);
  std::vector<std::vector<std::string>> rows = {{"id", "kind", "start_utc", "duration_s", "outcome", "subject", "events"}};
  for (const auto& s : sessions) {
    if (!s.error.empty()) continue;
    char d[32] = "-";
    if (s.duration_s >= 0) std::snprintf(d, sizeof d, "%.1f", s.duration_s);
    rows.push_back({s.id, s.kind, s.start_utc, d, s.outcome, s.subject.empty() ? "-" : s.subject,
                    std::to_string(s.events)});
  }
  print_table(rows);
  for (const auto& s : sessions)
    if (!s.error.empty())
      std::printf("%s: no readable manifest: %s\n", terminal_safe(s.folder).c_str(), terminal_safe(s.error).c_str());
  return 0;
}

int verify(const std::vector<std::string>& argv) {
  const size_t n = count_positionals(argv);
  const Args args("sessions verify",
                  "Checks each SESSION folder: the log reads without damage and every event decodes; the\n"
                  "manifest's event count, per-channel counts and types and first/last utime match the log;\n"
                  "each csv/ file has the right header and one row per event; recorded input-file hashes\n"
                  "(protocol, model, device config) still match (a missing file is a warning). A plain file\n"
                  "is checked as a bare LCM log. Exit 0 if all verify, 1 otherwise; one line per problem.",
                  {}, std::vector<std::string>(std::max<size_t>(n, 1), "SESSION..."), argv);
  if (args.print_help_if_requested()) return 0;
  int failed = 0;
  for (size_t i = 0; i < n; ++i) {
    const std::string& s = args.positional(i);
    const capture::VerifyResult r = capture::verify_session(s);
    // What a session folder holds is quoted in these lines: shown with its
    // control characters escaped.
    for (const auto& f : r.failures) std::printf("%s: %s\n", s.c_str(), terminal_safe(f).c_str());
    for (const auto& w : r.warnings) std::printf("%s: warning: %s\n", s.c_str(), terminal_safe(w).c_str());
    for (const auto& note : r.notes) std::printf("%s: note: %s\n", s.c_str(), terminal_safe(note).c_str());
    if (r.ok()) {
      std::printf("%s: ok (%lld events on %d channels)\n", s.c_str(), static_cast<long long>(r.events), r.channels);
    } else {
      ++failed;
    }
  }
  if (failed > 0) std::fprintf(stderr, "bws sessions verify: %d of %zu sessions failed\n", failed, n);
  return failed > 0 ? 1 : 0;
}

// The session id for default output names: the manifest's, else the folder or file stem.
std::string session_name(const fs::path& session) {
  std::ifstream in(session / "manifest.json");
  if (in) {
    try {
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      strict_json::require_shallow(text, (session / "manifest.json").string());
      const nlohmann::json m = nlohmann::json::parse(text);
      if (m.is_object() && m.contains("session_id") && m["session_id"].is_string()) return m["session_id"];
    } catch (const Error&) {
      // too deep to read: the folder name still names it
    } catch (const nlohmann::json::exception&) {
      // fall through: the folder name still names it
    }
  }
  const fs::path p = session.lexically_normal();
  return (p.has_filename() ? p : p.parent_path()).stem().string();
}

}  // namespace

int cmd_sessions(const std::vector<std::string>& argv) {
  static const char* kUsage =
      "usage: bws sessions list [DIR]\n"
      "       bws sessions verify SESSION...\n"
      "(each has --help; docs/capture.md)\n";
  if (argv.empty() || argv[0] == "--help" || argv[0] == "-h") {
    std::fputs(kUsage, argv.empty() ? stderr : stdout);
    return argv.empty() ? 2 : 0;
  }
  const std::vector<std::string> rest(argv.begin() + 1, argv.end());
  if (argv[0] == "list") return list(rest);
  if (argv[0] == "verify") return verify(rest);
  throw UsageError("sessions: unknown subcommand '" + argv[0] + "' (list, verify)");
}

int cmd_export(const std::vector<std::string>& argv) {
  const Args args("export",
                  "Regenerates files from SESSION's event log (not from its csv/): --csv writes one CSV per\n"
                  "channel with the session writer's columns and units; --mot writes the BWS_JOINTS hip and\n"
                  "knee angles as an OpenSim motion file (samples valid on both sides only). SESSION is a\n"
                  "session folder or a bare LCM log (e.g. from lcm-logger). Exit 1 if the log had damage;\n"
                  "what could be read is still written.",
                  {
                      {"csv", "", "one CSV per channel into --out DIR (default ./<session-id>-csv)", ""},
                      {"mot", "", "OpenSim .mot of the joint angles into --out FILE (default ./<session-id>.mot)", ""},
                      {"out", "PATH", "output folder (--csv) or file (--mot)", ""},
                  },
                  {"SESSION"}, argv);
  if (args.print_help_if_requested()) return 0;
  if (args.flag("csv") == args.flag("mot")) throw UsageError("export: give exactly one of --csv or --mot");
  const fs::path session = args.positional(0);
  fs::path log = session;
  if (fs::is_directory(session)) {
    log = session / "events.lcmlog";
  } else if (!fs::is_regular_file(session)) {
    throw Error(session.string() + ": no such session folder or log file");
  }
  const std::string name = session_name(session);
  capture::ExportResult r;
  if (args.flag("csv")) {
    const std::string out = args.has("out") ? args.str("out") : name + "-csv";
    r = capture::export_csv(log.string(), out);
    std::printf("%zu CSV files, %lld rows: %s\n", r.files.size(), static_cast<long long>(r.rows),
                fs::absolute(out).lexically_normal().c_str());
  } else {
    const std::string out = args.has("out") ? args.str("out") : name + ".mot";
    r = capture::export_mot(log.string(), out, name);
    std::printf("%lld rows (%lld samples not valid on both sides left out): %s\n", static_cast<long long>(r.rows),
                static_cast<long long>(r.skipped_rows), fs::absolute(out).lexically_normal().c_str());
  }
  for (const auto& note : r.notes) std::fprintf(stderr, "bws export: note: %s, not exported\n", terminal_safe(note).c_str());
  for (const auto& i : r.issues) std::fprintf(stderr, "bws export: %s\n", terminal_safe(i).c_str());
  return r.issues.empty() ? 0 : 1;
}

}  // namespace bws::app
