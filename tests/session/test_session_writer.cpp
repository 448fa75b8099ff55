// SessionWriter: folder layout, log read back with lcm::LogFile, CSV, manifest,
// determinism, flush bound, and the error paths (existing folder, uncreatable
// folder, disk full, time going backwards, wrong type on a channel).
#include <gtest/gtest.h>

#include "support/temp_dir.hpp"
#include <lcm/lcm-cpp.hpp>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sched.h>
#include <sstream>
#include <string>
#include <vector>

#include "bws/pattern.hpp"
#include "session/capture/atomic_file.hpp"
#include "session/capture/session_id.hpp"
#include "session/capture/session_writer.hpp"

namespace fs = std::filesystem;
using bws::capture::SessionOptions;
using bws::capture::SessionWriter;

namespace {

constexpr std::time_t kStart = 1706702400;  // 2024-01-31T12:00:00Z
constexpr std::time_t kEnd = kStart + 95;

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

using bws::test::TempDir;

SessionOptions options(const fs::path& out) {
  SessionOptions o;
  o.out_dir = out.string();
  o.seed = 7;
  o.start_utc = kStart;
  o.parameters = {{"speed_mps", 1.0}, {"profile", "healthy"}};
  o.fsync_on_flush = false;
  return o;
}

// A small mixed session: per 10 ms tick a joint-angle and a truth sample,
// every 50 ms a gait event, one protocol mark. Returns the number of events.
int write_session(SessionWriter& w, int ticks) {
  int n = 0;
  for (int k = 0; k < ticks; ++k) {
    const int64_t t = 10000LL * k;
    bws::joint_angles_t j{};
    bws::msgs_pattern::fill(j, k);
    j.utime = t;
    w.publish(j);
    bws::truth_t tr{};
    bws::msgs_pattern::fill(tr, k);
    tr.utime = t;
    w.publish(tr);
    n += 2;
    if (k % 5 == 0) {
      bws::gait_event_t e{};
      bws::msgs_pattern::fill(e, k);
      e.utime = t;
      w.publish(e);
      ++n;
    }
    if (k == 3) {
      bws::protocol_event_t p{};
      p.utime = t;
      p.phase = "walk";
      p.text = "mark, with comma";
      w.publish(bws::channels::BWS_PROTOCOL, p, t);
      ++n;
    }
  }
  return n;
}

TEST(SessionId, DeterministicFromKindTimeAndSeed) {
  EXPECT_EQ(bws::capture::make_session_id("sim", kStart, 7), "sim-20240131T120000Z-seed7");
  EXPECT_EQ(bws::capture::utc_iso8601(kStart), "2024-01-31T12:00:00Z");
  try {
    bws::capture::make_session_id("Sim/x", kStart, 7);
    FAIL() << "bad kind accepted";
  } catch (const bws::Error& e) {
    EXPECT_STREQ(e.what(),
                 "session kind 'Sim/x' is not usable in a folder name (want lowercase words like "
                 "'sim' or 'live-run')");
  }
}

TEST(SessionWriter, LayoutLogCsvAndManifest) {
  TempDir tmp;
  int n = 0;
  std::string dir;
  {
    SessionWriter w(options(tmp.path()));
    dir = w.dir();
    EXPECT_EQ(w.id(), "sim-20240131T120000Z-seed7");
    EXPECT_EQ(dir, (tmp.path() / "sim-20240131T120000Z-seed7").string());
    n = write_session(w, 40);
    w.set_manifest("subject", {{"pseudonym", "S01"}, {"height_m", 1.75}});
    w.finish("completed", kEnd);
    EXPECT_EQ(w.event_count(), n);
  }
  // The log, read back with LCM's own reader.
  lcm::LogFile log(dir + "/events.lcmlog", "r");
  ASSERT_TRUE(log.good());
  int count = 0, joints = 0;
  int64_t last = -1;
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    EXPECT_EQ(ev->eventnum, count);
    EXPECT_GE(ev->timestamp, last);
    last = ev->timestamp;
    if (ev->channel == "BWS_JOINTS") {
      bws::joint_angles_t got{};
      ASSERT_EQ(got.decode(ev->data, 0, ev->datalen), ev->datalen);
      bws::joint_angles_t want{};
      bws::msgs_pattern::fill(want, joints);
      want.utime = 10000LL * joints;
      EXPECT_EQ(got.utime, ev->timestamp);  // log time is the session clock
      EXPECT_EQ(got.hip_deg[1][2], want.hip_deg[1][2]);
      EXPECT_EQ(got.knee_deg[0][0], want.knee_deg[0][0]);
      ++joints;
    }
    ++count;
  }
  EXPECT_EQ(count, n);
  EXPECT_EQ(joints, 40);
  EXPECT_EQ(last, 390000);

  // CSV: header from the field names, then one row per message.
  const std::string ev_csv = slurp(dir + "/csv/BWS_GAIT_EVENT.csv");
  std::string expect = "utime_us,side,kind,t_s,cycle_index\n";
  for (int k = 0; k < 40; k += 5) {
    bws::gait_event_t e{};
    bws::msgs_pattern::fill(e, k);
    e.utime = 10000LL * k;
    bws::csv::Csv<bws::gait_event_t>::row(expect, e);
  }
  EXPECT_EQ(ev_csv, expect);
  EXPECT_EQ(slurp(dir + "/csv/BWS_PROTOCOL.csv"),
            "utime_us,phase_index,phase,kind,text\n30000,0,walk,0,\"mark, with comma\"\n");
  std::vector<std::string> csvs;
  for (const auto& e : fs::directory_iterator(dir + "/csv")) csvs.push_back(e.path().filename());
  std::sort(csvs.begin(), csvs.end());
  EXPECT_EQ(csvs, (std::vector<std::string>{"BWS_GAIT_EVENT.csv", "BWS_JOINTS.csv",
                                            "BWS_PROTOCOL.csv", "BWS_TRUTH.csv"}));

  const auto m = nlohmann::json::parse(slurp(dir + "/manifest.json"));
  EXPECT_EQ(m["session_id"], "sim-20240131T120000Z-seed7");
  EXPECT_EQ(m["seed"], 7);
  EXPECT_EQ(m["outcome"], "completed");
  EXPECT_EQ(m["start_utc"], "2024-01-31T12:00:00Z");
  EXPECT_EQ(m["end_utc"], "2024-01-31T12:01:35Z");
  EXPECT_EQ(m["software"]["version"], bws::capture::software_version());
  EXPECT_EQ(m["parameters"]["profile"], "healthy");
  EXPECT_EQ(m["subject"]["pseudonym"], "S01");
  EXPECT_EQ(m["events"], n);
  EXPECT_EQ(m["channels"]["BWS_GAIT_EVENT"]["events"], 8);
  EXPECT_EQ(m["channels"]["BWS_TRUTH"]["type"], "truth_t");
  EXPECT_EQ(m["last_utime"], 390000);
  EXPECT_FALSE(fs::exists(dir + "/manifest.json.tmp"));
}

TEST(SessionWriter, SameInputsGiveIdenticalBytes) {
  TempDir a, b;
  std::string da, db;
  for (auto* t : {&a, &b}) {
    SessionWriter w(options(t->path()));
    write_session(w, 120);
    w.finish("completed", kEnd);
    (t == &a ? da : db) = w.dir();
  }
  for (const char* f : {"events.lcmlog", "csv/BWS_JOINTS.csv", "csv/BWS_TRUTH.csv",
                        "csv/BWS_GAIT_EVENT.csv", "csv/BWS_PROTOCOL.csv", "manifest.json"}) {
    const std::string x = slurp(da + "/" + f), y = slurp(db + "/" + f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_TRUE(x == y) << f << " differs";
  }
}

TEST(SessionWriter, RefusesToOverwriteAnExistingSession) {
  TempDir tmp;
  {
    SessionWriter w(options(tmp.path()));
    write_session(w, 3);
    w.finish("completed", kEnd);
  }
  const std::string before = slurp(tmp.path() / "sim-20240131T120000Z-seed7/events.lcmlog");
  try {
    SessionWriter again(options(tmp.path()));
    FAIL() << "existing folder reused";
  } catch (const bws::Error& e) {
    EXPECT_EQ(std::string(e.what()), "session folder " +
                                         (tmp.path() / "sim-20240131T120000Z-seed7").string() +
                                         " already exists; refusing to overwrite it");
  }
  EXPECT_EQ(slurp(tmp.path() / "sim-20240131T120000Z-seed7/events.lcmlog"), before);
}

TEST(SessionWriter, TakesTheNextFreeNameWhenAsked) {
  TempDir tmp;
  SessionOptions o = options(tmp.path());
  o.new_name_if_taken = true;
  std::string first_log;
  {
    SessionWriter w(o);
    write_session(w, 3);
    w.finish("completed", kEnd);
    first_log = slurp(w.dir() + "/events.lcmlog");
  }
  SessionWriter second(o);
  EXPECT_EQ(second.id(), "sim-20240131T120000Z-seed7-2");
  EXPECT_EQ(second.dir(), (tmp.path() / "sim-20240131T120000Z-seed7-2").string());
  SessionWriter third(o);
  EXPECT_EQ(third.id(), "sim-20240131T120000Z-seed7-3");
  EXPECT_EQ(slurp(tmp.path() / "sim-20240131T120000Z-seed7/events.lcmlog"), first_log);
}

TEST(SessionWriter, UncreatableFolderNamesThePath) {
  TempDir tmp;
  std::ofstream(tmp.path() / "file") << "x";
  const std::string out = (tmp.path() / "file" / "sub").string();
  try {
    SessionWriter w(options(out));
    FAIL() << "folder under a regular file accepted";
  } catch (const bws::Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot create session output folder " + out + ": Not a directory");
  }
}

TEST(SessionWriter, TimeMustNotGoBackwardsAndChannelsKeepTheirType) {
  TempDir tmp;
  SessionWriter w(options(tmp.path()));
  bws::gait_event_t e{};
  e.utime = 5000;
  w.publish(e);
  e.utime = 4000;
  try {
    w.publish(e);
    FAIL();
  } catch (const bws::Error& err) {
    EXPECT_STREQ(err.what(),
                 "message on BWS_GAIT_EVENT at utime 4000 us is earlier than the previous message "
                 "(5000 us); session time must not go backwards");
  }
  bws::truth_t t{};
  try {
    w.publish(bws::channels::BWS_GAIT_EVENT, t, 6000);
    FAIL();
  } catch (const bws::Error& err) {
    EXPECT_STREQ(err.what(), "channel BWS_GAIT_EVENT carries gait_event_t, not truth_t");
  }
  w.finish("completed", kEnd);
  EXPECT_EQ(w.event_count(), 1);  // rejected messages left no trace
  EXPECT_EQ(slurp(w.dir() + "/csv/BWS_GAIT_EVENT.csv"),
            "utime_us,side,kind,t_s,cycle_index\n5000,0,0,0,0\n");
}

int events_on_disk(const std::string& path) {
  lcm::LogFile log(path, "r");
  int n = 0;
  while (log.good() && log.readNextEvent() != nullptr) ++n;
  return n;
}

TEST(SessionWriter, DataReachesTheFileWithinTheFlushInterval) {
  TempDir tmp;
  SessionOptions o = options(tmp.path());
  o.flush_interval_us = 100000;
  o.flush_max_events = 1000;
  SessionWriter w(o);
  const std::string log = w.dir() + "/events.lcmlog";
  bws::treadmill_t tm{};
  for (int k = 0; k <= 25; ++k) {  // utime 0 .. 250 ms
    tm.utime = 10000LL * k;
    w.publish(tm);
  }
  // Flushes happened at 100 ms (events 0..10) and 200 ms (0..20); the last 5 wait.
  EXPECT_EQ(events_on_disk(log), 21);
  const std::string csv = slurp(w.dir() + "/csv/BWS_TREADMILL.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 21);
  w.flush();
  EXPECT_EQ(events_on_disk(log), 26);
}

// A batch run's CSV files wait for csv_write_bytes (large writes cost the
// kernel less per byte); the log still reaches the file at every flush, and
// flush() writes every CSV row.
TEST(SessionWriter, CsvRowsWaitForTheirWriteSizeButTheLogDoesNot) {
  TempDir tmp;
  SessionOptions o = options(tmp.path());
  o.flush_interval_us = 100000;
  o.csv_write_bytes = 1000;
  SessionWriter w(o);
  const std::string log = w.dir() + "/events.lcmlog", csv = w.dir() + "/csv/BWS_TREADMILL.csv";
  const std::string header = "utime_us,commanded_speed_mps,actual_speed_mps,commanded_accel_mps2,actual_accel_mps2,"
                             "drive_state,running\n";
  bws::treadmill_t tm{};
  tm.commanded_speed_mps = tm.actual_speed_mps = 0.8;
  for (int k = 0; k <= 25; ++k) {  // utime 0 .. 250 ms; each row "N0000,0.8,0.8,0,0,0,0\n" is ~25 bytes
    tm.utime = 10000LL * k;
    w.publish(tm);
  }
  EXPECT_EQ(events_on_disk(log), 21);  // as without csv_write_bytes
  EXPECT_EQ(slurp(csv), "");            // ~500 bytes of rows and the header: under 1000, not written yet
  for (int k = 26; k <= 60; ++k) {
    tm.utime = 10000LL * k;
    w.publish(tm);
  }
  // A flush that found 1000+ bytes waiting wrote them all, whole rows; the
  // rows after it wait again; flush() writes them.
  const std::string written = slurp(csv);
  EXPECT_GE(written.size(), 1000u);
  EXPECT_EQ(written.substr(0, header.size()), header);
  EXPECT_EQ(written.back(), '\n');
  w.flush();
  const std::string all = slurp(csv);
  EXPECT_EQ(std::count(all.begin(), all.end(), '\n'), 1 + 61);
  EXPECT_LT(written.size(), all.size());
  EXPECT_EQ(all.substr(0, written.size()), written);
  EXPECT_EQ(events_on_disk(log), 61);
}

TEST(SessionWriter, EventBoundAlsoFlushes) {
  TempDir tmp;
  SessionOptions o = options(tmp.path());
  o.flush_max_events = 10;
  SessionWriter w(o);
  bws::harness_force_t f{};
  for (int k = 0; k < 25; ++k) w.publish(f);  // all at utime 0
  EXPECT_EQ(events_on_disk(w.dir() + "/events.lcmlog"), 20);
}

TEST(SessionWriter, AbandonedSessionIsMarkedAbortedAndReadable) {
  TempDir tmp;
  std::string dir;
  {
    SessionWriter w(options(tmp.path()));
    dir = w.dir();
    EXPECT_EQ(nlohmann::json::parse(slurp(dir + "/manifest.json"))["outcome"], "running");
    write_session(w, 10);
  }
  const auto m = nlohmann::json::parse(slurp(dir + "/manifest.json"));
  EXPECT_EQ(m["outcome"], "aborted");
  EXPECT_TRUE(m["end_utc"].is_null());
  EXPECT_EQ(events_on_disk(dir + "/events.lcmlog"), m["events"].get<int>());
}

TEST(AtomicFile, ReplacesWholeOrKeepsTheOld) {
  TempDir tmp;
  const std::string p = (tmp.path() / "manifest.json").string();
  bws::capture::write_file_atomic(p, "{\"v\": 1}\n");
  bws::capture::write_file_atomic(p, "{\"v\": 2}\n");
  EXPECT_EQ(slurp(p), "{\"v\": 2}\n");
  EXPECT_FALSE(fs::exists(p + ".tmp"));
  // rename onto a directory fails: the target is untouched and no .tmp remains.
  fs::create_directory(tmp.path() / "d");
  const std::string d = (tmp.path() / "d").string();
  try {
    bws::capture::write_file_atomic(d, "x");
    FAIL();
  } catch (const bws::Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot rename " + d + ".tmp to " + d + ": Is a directory");
  }
  EXPECT_TRUE(fs::is_directory(d));
  EXPECT_FALSE(fs::exists(d + ".tmp"));
  const std::string missing = (tmp.path() / "no" / "m.json").string();
  try {
    bws::capture::write_file_atomic(missing, "x");
    FAIL();
  } catch (const bws::Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot create " + missing + ".tmp: No such file or directory");
  }
}

// Disk full, for real: a 64 KiB tmpfs in a private mount namespace, in a child
// process so the namespace does not leak into other tests. The child reports
// "error|events-readable" (or "SKIP reason") through a pipe.
TEST(SessionWriter, DiskFullGivesAnErrorNamingTheFileAndKeepsTheData) {
  TempDir tmp;
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    std::string report;
    if (::unshare(CLONE_NEWNS) != 0 || ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
        ::mount("tmpfs", tmp.path().c_str(), "tmpfs", 0, "size=64k") != 0) {
      report = std::string("SKIP cannot mount a small tmpfs (needs root / mount namespaces): ") +
               std::strerror(errno);
    } else {
      std::string dir;
      try {
        SessionWriter w(options(tmp.path()));
        dir = w.dir();
        bws::gait_cycle_t c{};
        for (int k = 0; k < 1000; ++k) {  // ~1.7 kB each: far more than 64 KiB
          bws::msgs_pattern::fill(c, k);
          w.publish(c);
        }
        report = "no error";
      } catch (const bws::Error& e) {
        report = e.what();
      }
      report += "|" + std::to_string(events_on_disk(dir + "/events.lcmlog"));
    }
    (void)!::write(fds[1], report.data(), report.size());
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string report;
  char buf[512];
  for (ssize_t r; (r = ::read(fds[0], buf, sizeof buf)) > 0;) report.append(buf, static_cast<size_t>(r));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (report.rfind("SKIP", 0) == 0) GTEST_SKIP() << report;
  const std::string dir = (tmp.path() / "sim-20240131T120000Z-seed7").string();
  EXPECT_NE(report.find("cannot write " + dir + "/"), std::string::npos) << report;
  EXPECT_NE(report.find(": No space left on device|"), std::string::npos) << report;
  const int readable = std::stoi(report.substr(report.find('|') + 1));
  EXPECT_GT(readable, 10) << report;  // what was flushed before the disk filled is still there
}

}  // namespace
