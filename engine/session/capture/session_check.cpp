#include "session/capture/session_check.hpp"
#include "core/strict_json.hpp"
#include "core/input_file.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bws/csv.hpp"
#include "core/error.hpp"
#include "session/capture/log_reader.hpp"
#include "core/sha256.hpp"

namespace bws {
namespace capture {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "bws-session/1";

json read_manifest(const fs::path& file) {
  require_regular_file(file.string(), file.string());
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  strict_json::require_shallow(ss.str(), file.string());
  try {
    json m = json::parse(ss.str());
    if (!m.is_object()) throw Error(file.string() + ": not a JSON object");
    return m;
  } catch (const json::exception& e) {
    throw Error(file.string() + ": not valid JSON (" + e.what() + ")");
  }
}

std::string str_or(const json& m, const char* key, const std::string& fallback = "") {
  const auto it = m.find(key);
  return it != m.end() && it->is_string() ? it->get<std::string>() : fallback;
}
int64_t int_or(const json& m, const char* key, int64_t fallback) {
  const auto it = m.find(key);
  return it != m.end() && it->is_number_integer() ? it->get<int64_t>() : fallback;
}

using HeaderFn = void (*)(std::string&);
std::array<HeaderFn, LogReader::kKnown> csv_headers() {
  std::array<HeaderFn, LogReader::kKnown> t{};
#define BWS_CAPTURE_HEADER(ch, type) t[channel_of<type>::index] = &csv::Csv<type>::header;
  BWS_FOR_EACH_CHANNEL(BWS_CAPTURE_HEADER)
#undef BWS_CAPTURE_HEADER
  return t;
}

int channel_index(const std::string& name) {
  for (size_t i = 0; i < channels::kAll.size(); ++i)
    if (channels::kAll[i].channel == name) return static_cast<int>(i);
  return -1;
}

struct CsvCount {
  bool readable = false;
  std::string header;  // first line, without '\n'
  int64_t rows = 0;    // lines after the header
  bool partial = false;  // last line has no '\n'
};

CsvCount count_csv(const fs::path& file) {
  CsvCount c;
  std::FILE* f = std::fopen(file.c_str(), "rb");
  if (f == nullptr) return c;
  c.readable = true;
  std::vector<char> buf(1 << 20);
  int64_t lines = 0;
  bool in_header = true;
  char last = '\n';
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), f)) > 0) {
    const char* p = buf.data();
    const char* end = p + n;
    if (in_header) {
      const char* nl = static_cast<const char*>(std::memchr(p, '\n', n));
      c.header.append(p, nl == nullptr ? end : nl);
      if (nl != nullptr) in_header = false;
    }
    lines += std::count(p, end, '\n');
    last = end[-1];
  }
  std::fclose(f);
  c.partial = last != '\n';
  c.rows = lines + (c.partial ? 1 : 0) - 1;
  if (c.rows < 0) c.rows = 0;
  return c;
}

// A recorded hash of an input file: a missing file can only be warned about
// (it may live on another machine); a different hash means it changed.
void check_hash(VerifyResult& r, const std::string& what, const std::string& path, const std::string& expected) {
  if (path.empty()) {
    r.warnings.push_back(what + " hash recorded without a path; not checked");
    return;
  }
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec)) {
    r.failures.push_back(what + " " + path + " is not a regular file (a folder, a device or a pipe); the manifest "
                         "records a file's sha256");
    return;
  }
  if (!fs::is_regular_file(path, ec)) {
    r.warnings.push_back(what + " " + path + " is missing; its sha256 cannot be checked");
    return;
  }
  const std::string actual = file_sha256_hex(path);
  if (actual != expected)
    r.failures.push_back(what + " " + path + " has sha256 " + actual + ", the manifest records " + expected);
}

void check_hashes(VerifyResult& r, const json& m) {
  if (const auto p = m.find("protocol"); p != m.end() && p->is_object() && p->contains("sha256"))
    check_hash(r, "protocol", str_or(*p, "path"), str_or(*p, "sha256"));
  if (const auto p = m.find("model"); p != m.end() && p->is_object()) {
    const std::string id = str_or(*p, "id");
    const auto at = id.rfind("@sha256:");
    if (at != std::string::npos) check_hash(r, "model", str_or(*p, "path"), id.substr(at + 8));
  }
  if (const auto h = m.find("device_config_sha256"); h != m.end() && h->is_string()) {
    std::string path;
    if (const auto d = m.find("device_config"); d != m.end() && d->is_object()) path = str_or(*d, "source");
    check_hash(r, "device config", path, h->get<std::string>());
  }
}

struct LogCounts {
  int64_t first_utime = -1, last_utime = -1;  // over known channels
  int64_t known_events = 0;
};

// session_clock: the log is a bws session's, whose events carry their
// message's utime as timestamp (a bare log may be lcm-logger's: wall time).
LogCounts read_log(LogReader& log, VerifyResult& r, bool session_clock) {
  LogCounts lc;
  AllMessages msgs;
  RawEvent ev;
  // A bws session records every message at its own utime (SessionWriter);
  // a payload clock that differs is damage the framing cannot show, and a
  // replay would follow it (RecordedLog drops such events).
  int64_t clock_mismatches = 0;
  std::string first_mismatch;
  while (log.next(ev)) {
    if (ev.channel_index < 0) continue;
    log.visit(ev, msgs, [&](const auto& m) {
      if (session_clock && m.utime != ev.timestamp && clock_mismatches++ == 0)
        first_mismatch = std::string(ev.channel) + " event " + std::to_string(ev.eventnum) + " at byte offset " +
                         std::to_string(ev.offset) + ": utime " + std::to_string(m.utime) + " us, log timestamp " +
                         std::to_string(ev.timestamp) + " us";
    });
    if (lc.known_events++ == 0) lc.first_utime = ev.timestamp;
    lc.last_utime = ev.timestamp;
  }
  for (const auto& i : log.issues()) r.failures.push_back(i.text);
  if (clock_mismatches > 0)
    r.failures.push_back(log.path() + ": " + std::to_string(clock_mismatches) +
                         " event(s) whose message utime is not their log timestamp (first: " + first_mismatch + ")");
  r.notes = log.notes();
  r.events = log.events();
  r.channels = static_cast<int>(log.unknown().size());
  for (size_t i = 0; i < LogReader::kKnown; ++i) r.channels += log.count(static_cast<int>(i)) > 0 ? 1 : 0;
  return lc;
}

void check_channels(VerifyResult& r, const json& m, const fs::path& dir, const LogReader& log) {
  const auto chans = m.find("channels");
  if (chans == m.end() || !chans->is_object()) {
    r.failures.push_back("manifest has no \"channels\" object");
    return;
  }
  static const auto headers = csv_headers();
  std::array<bool, LogReader::kKnown> listed{};
  bool legacy_header_noted = false;
  for (auto it = chans->begin(); it != chans->end(); ++it) {
    const std::string& name = it.key();
    const json& c = it.value();
    const int idx = channel_index(name);
    if (idx < 0) {
      r.failures.push_back("manifest lists channel " + name + ", which bws does not know");
      continue;
    }
    listed[static_cast<size_t>(idx)] = true;
    const std::string type = str_or(c, "type");
    const std::string expected_type(channels::kAll[static_cast<size_t>(idx)].type_name);
    if (type != expected_type)
      r.failures.push_back("manifest says " + name + " carries '" + type + "', bws channels carry " + expected_type);
    const int64_t events = int_or(c, "events", -1);
    const int64_t in_log = log.count(idx);
    if (events != in_log)
      r.failures.push_back("manifest says " + name + " has " + std::to_string(events) + " events, the log has " +
                           std::to_string(in_log));
    const std::string csv = str_or(c, "csv");
    if (csv.empty()) continue;
    const CsvCount cc = count_csv(dir / csv);
    if (!cc.readable) {
      r.failures.push_back(csv + " is missing or unreadable");
      continue;
    }
    std::string header;
    headers[static_cast<size_t>(idx)](header);
    header.pop_back();  // '\n'
    // Sessions written before 2026-12-25 name the time column "utime", not
    // "utime_us": the same columns, so their files are checked as they are.
    const bool legacy = header.compare(0, 9, "utime_us,") == 0 && cc.header == "utime" + header.substr(8);
    if (legacy) {
      if (!legacy_header_noted) r.notes.push_back("csv/ headers name the time column 'utime' (written before 2026-12-25; now 'utime_us')");
      legacy_header_noted = true;
    } else if (cc.header != header) {
      r.failures.push_back(csv + " header differs from the " + expected_type + " columns");
    }
    if (cc.partial) r.failures.push_back(csv + " ends in a partial row");
    if (cc.rows != in_log)
      r.failures.push_back(csv + " has " + std::to_string(cc.rows) + " rows, the log has " + std::to_string(in_log) +
                           " " + name + " events");
  }
  for (size_t i = 0; i < LogReader::kKnown; ++i) {
    if (!listed[i] && log.count(static_cast<int>(i)) > 0)
      r.failures.push_back("the log has " + std::to_string(log.count(static_cast<int>(i))) + " events on " +
                           std::string(channels::kAll[i].channel) + ", the manifest lists none");
  }
}

}  // namespace

std::vector<SessionSummary> list_sessions(const std::string& dir) {
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) throw Error("cannot list sessions in " + dir + ": " + ec.message());
  std::vector<SessionSummary> out;
  for (const auto& entry : it) {
    if (!entry.is_directory()) continue;
    SessionSummary s;
    s.folder = entry.path().string();
    try {
      const json m = read_manifest(entry.path() / "manifest.json");
      if (str_or(m, "format") != kFormat) throw Error("format is not " + std::string(kFormat));
      s.id = str_or(m, "session_id", entry.path().filename().string());
      s.kind = str_or(m, "kind");
      s.start_utc = str_or(m, "start_utc");
      s.outcome = str_or(m, "outcome");
      if (const auto sub = m.find("subject"); sub != m.end() && sub->is_object()) s.subject = str_or(*sub, "pseudonym");
      s.events = int_or(m, "events", 0);
      const int64_t first = int_or(m, "first_utime", -1), last = int_or(m, "last_utime", -1);
      if (first >= 0 && last >= first) s.duration_s = static_cast<double>(last - first) * 1e-6;
    } catch (const std::exception& e) {
      SessionSummary bad;
      bad.folder = s.folder;
      bad.error = fs::exists(entry.path() / "manifest.json") ? e.what() : "no manifest.json";
      s = bad;
    }
    out.push_back(s);
  }
  std::sort(out.begin(), out.end(), [](const SessionSummary& a, const SessionSummary& b) {
    if (a.error.empty() != b.error.empty()) return a.error.empty();
    if (!a.error.empty()) return a.folder < b.folder;
    if (a.start_utc != b.start_utc) return a.start_utc < b.start_utc;
    return a.id < b.id;
  });
  return out;
}

VerifyResult verify_session(const std::string& path) {
  VerifyResult r;
  const fs::path p(path);
  try {
    if (fs::is_regular_file(p)) {
      LogReader log(path);
      read_log(log, r, false);
      return r;
    }
    if (!fs::is_directory(p)) {
      r.failures.push_back("no such session folder or log file");
      return r;
    }
    json m;
    try {
      m = read_manifest(p / "manifest.json");
    } catch (const Error& e) {
      r.failures.push_back(e.what());
    }
    std::string log_name = "events.lcmlog";
    if (const auto f = m.find("files"); f != m.end() && f->is_object()) log_name = str_or(*f, "log", log_name);
    LogReader log((p / log_name).string());
    const LogCounts lc = read_log(log, r, !m.is_null());
    if (m.is_null()) return r;
    if (str_or(m, "format") != kFormat)
      r.failures.push_back("manifest format is '" + str_or(m, "format") + "', expected " + kFormat);
    const std::string outcome = str_or(m, "outcome");
    if (outcome == "running")
      r.warnings.push_back("outcome is 'running': the session never finished, the manifest counts are not final");
    const int64_t events = int_or(m, "events", -1);
    if (events != lc.known_events)
      r.failures.push_back("manifest says " + std::to_string(events) + " events, the log has " +
                           std::to_string(lc.known_events) + " on bws channels");
    const int64_t first = int_or(m, "first_utime", -1), last = int_or(m, "last_utime", -1);
    if (first >= 0 && first != lc.first_utime)
      r.failures.push_back("manifest first_utime " + std::to_string(first) + " us, the log's first event is at " +
                           std::to_string(lc.first_utime) + " us");
    if (last >= 0 && last != lc.last_utime)
      r.failures.push_back("manifest last_utime " + std::to_string(last) + " us, the log's last event is at " +
                           std::to_string(lc.last_utime) + " us");
    check_channels(r, m, p, log);
    check_hashes(r, m);
  } catch (const std::exception& e) {
    r.failures.push_back(e.what());
  }
  return r;
}

}  // namespace capture
}  // namespace bws
