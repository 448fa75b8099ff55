// `bws sessions list|verify` and `bws export` on real `bws simulate` sessions,
// intact and damaged by hand: truncated log, overwritten region, edited
// manifest, deleted CSV row, appended unknown channel, changed input file.
// The exports are checked against the session's own csv/ files.
#include "cli_runner.hpp"

#include <gmock/gmock.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

using namespace bws_cli;
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

// One simulated session for all tests; each test damages its own copy.
class SessionsCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    base_ = new fs::path(fresh_dir("sessions"));
    const CliResult r = run("simulate --duration 6 --seed 3 --out " + (*base_ / "src").string());
    ASSERT_EQ(r.code, 0) << r.err;
    source_ = new fs::path(last_line(r.out));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*base_);
    delete base_;
    delete source_;
  }
  // A private copy of the session, named like the original.
  fs::path copy(const std::string& name) {
    const fs::path d = *base_ / name / source_->filename();
    fs::remove_all(d.parent_path());
    fs::create_directories(d.parent_path());
    fs::copy(*source_, d, fs::copy_options::recursive);
    return d;
  }
  static nlohmann::json manifest(const fs::path& s) { return nlohmann::json::parse(slurp(s / "manifest.json")); }
  static fs::path* base_;
  static fs::path* source_;
};
fs::path* SessionsCli::base_ = nullptr;
fs::path* SessionsCli::source_ = nullptr;

uint64_t be(const std::string& b, size_t at, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<size_t>(i)]);
  return v;
}

// Event offsets of an intact log, walked straight from the headers.
std::vector<size_t> event_offsets(const std::string& log) {
  std::vector<size_t> o;
  for (size_t p = 0; p + 28 <= log.size();) {
    o.push_back(p);
    p += 28 + be(log, p + 20, 4) + be(log, p + 24, 4);
  }
  return o;
}

void write_bytes(const fs::path& p, const std::string& b) { std::ofstream(p, std::ios::binary) << b; }

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> v;
  std::string cell;
  std::istringstream in(s);
  while (std::getline(in, cell, sep)) v.push_back(cell);
  return v;
}

}  // namespace

TEST_F(SessionsCli, IntactSessionVerifies) {
  const fs::path s = copy("ok");
  const CliResult r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  const auto m = manifest(s);
  EXPECT_EQ(r.out, s.string() + ": ok (" + std::to_string(m["events"].get<int64_t>()) + " events on " +
                       std::to_string(m["channels"].size()) + " channels)\n");
}

TEST_F(SessionsCli, ListShowsSessionsByStartAndUnreadableFoldersWithTheReason) {
  const fs::path dir = *base_ / "list";
  fs::remove_all(dir);
  const CliResult a = run("simulate --duration 4 --seed 11 --out " + dir.string());
  ASSERT_EQ(a.code, 0) << a.err;
  fs::copy(*source_, dir / source_->filename(), fs::copy_options::recursive);
  auto with_subject = manifest(dir / source_->filename());  // as `bws run` records it
  // A terminal escape in a manifest's text is listed escaped, not obeyed.
  with_subject["subject"] = {{"pseudonym", "P07\x1b[2J"}, {"lovett", 3}};
  write_bytes(dir / source_->filename() / "manifest.json", with_subject.dump(2));
  fs::create_directories(dir / "empty");
  fs::create_directories(dir / "broken");
  write_bytes(dir / "broken" / "manifest.json", "{\"format\": ");
  const CliResult r = run("sessions list " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), 5u) << r.out;
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos);
  EXPECT_THAT(out[0], ::testing::StartsWith("id "));
  // Two readable sessions, sorted by start_utc (the copied one started first).
  std::vector<nlohmann::json> ms = {with_subject, manifest(fs::path(last_line(a.out)))};
  std::sort(ms.begin(), ms.end(), [](const auto& x, const auto& y) {
    return std::make_pair(x["start_utc"].template get<std::string>(), x["session_id"].template get<std::string>()) <
           std::make_pair(y["start_utc"].template get<std::string>(), y["session_id"].template get<std::string>());
  });
  for (size_t i = 0; i < 2; ++i) {
    std::istringstream row(out[1 + i]);
    std::string id, kind, start, duration, outcome, subject, events;
    row >> id >> kind >> start >> duration >> outcome >> subject >> events;
    EXPECT_EQ(id, ms[i]["session_id"]);
    EXPECT_EQ(kind, "sim");
    EXPECT_EQ(start, ms[i]["start_utc"]);
    char d[32];
    std::snprintf(d, sizeof d, "%.1f", (ms[i]["last_utime"].get<double>() - ms[i]["first_utime"].get<double>()) * 1e-6);
    EXPECT_EQ(duration, d);
    EXPECT_EQ(outcome, ms[i]["outcome"]);
    EXPECT_EQ(subject, ms[i].contains("subject") ? "P07\\x1b[2J" : "-");
    EXPECT_EQ(events, std::to_string(ms[i]["events"].get<int64_t>()));
  }
  EXPECT_EQ(out[3].rfind((dir / "broken").string() + ": no readable manifest: " +
                             (dir / "broken" / "manifest.json").string() + ": not valid JSON",
                         0),
            0u)
      << out[3];
  EXPECT_EQ(out[4], (dir / "empty").string() + ": no readable manifest: no manifest.json");
  const CliResult missing = run("sessions list " + (dir / "nope").string());
  EXPECT_EQ(missing.code, 1);
  EXPECT_THAT(missing.err, HasSubstr("bws sessions: cannot list sessions in " + (dir / "nope").string()));
}

TEST_F(SessionsCli, TruncatedLogFailsWithTheEventOffset) {
  const fs::path s = copy("truncated");
  const std::string log = slurp(s / "events.lcmlog");
  const auto off = event_offsets(log);
  const size_t k = off.size() / 2;
  write_bytes(s / "events.lcmlog", log.substr(0, off[k] + 40));
  const CliResult r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr(s.string() + ": " + (s / "events.lcmlog").string() + ": truncated event at byte offset " +
                               std::to_string(off[k]) + " (event " + std::to_string(be(log, off[k] + 4, 8)) + ")\n"));
  EXPECT_THAT(r.out, HasSubstr(s.string() + ": manifest says " + std::to_string(manifest(s)["events"].get<int64_t>()) +
                               " events, the log has " + std::to_string(k) + " on bws channels\n"));
  EXPECT_THAT(r.err, HasSubstr("1 of 1 sessions failed"));
}

TEST_F(SessionsCli, OverwrittenRegionIsResynchronisedAndTheRestStillRead) {
  const fs::path s = copy("garbage");
  std::string log = slurp(s / "events.lcmlog");
  const auto off = event_offsets(log);
  const size_t g = off[off.size() / 2];
  log.replace(g, 100, std::string(100, '\x5A'));
  write_bytes(s / "events.lcmlog", log);
  size_t lost = 0, resync = 0;
  for (size_t o : off) {
    if (o >= g && o < g + 100) ++lost;
    if (resync == 0 && o >= g + 100) resync = o;
  }
  const CliResult r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr(s.string() + ": " + (s / "events.lcmlog").string() + ": corrupt data at byte offset " +
                               std::to_string(g) + ", resynchronised at byte offset " + std::to_string(resync) + " (" +
                               std::to_string(resync - g) + " bytes skipped)\n"));
  const int64_t events = manifest(s)["events"].get<int64_t>();
  EXPECT_THAT(r.out, HasSubstr(s.string() + ": manifest says " + std::to_string(events) + " events, the log has " +
                               std::to_string(events - static_cast<int64_t>(lost)) + " on bws channels\n"));
}

TEST_F(SessionsCli, EditedManifestCountFails) {
  const fs::path s = copy("count");
  auto m = manifest(s);
  const int64_t n = m["channels"]["BWS_JOINTS"]["events"].get<int64_t>();
  m["channels"]["BWS_JOINTS"]["events"] = n + 1;
  write_bytes(s / "manifest.json", m.dump(2));
  const CliResult r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, s.string() + ": manifest says BWS_JOINTS has " + std::to_string(n + 1) + " events, the log has " +
                       std::to_string(n) + "\n");
}

TEST_F(SessionsCli, DeletedCsvRowFails) {
  const fs::path s = copy("csvrow");
  const auto rows = lines(slurp(s / "csv" / "BWS_IMU.csv"));
  ASSERT_GT(rows.size(), 10u);
  std::string text;
  for (size_t i = 0; i < rows.size(); ++i)
    if (i != 5) text += rows[i] + "\n";
  write_bytes(s / "csv" / "BWS_IMU.csv", text);
  const CliResult r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, s.string() + ": csv/BWS_IMU.csv has " + std::to_string(rows.size() - 2) + " rows, the log has " +
                       std::to_string(rows.size() - 1) + " BWS_IMU events\n");
}

// The CSV time column is utime_us; a session written before 2026-12-25 says
// utime, and verifies with a note. Any other header change still fails.
TEST_F(SessionsCli, CsvHeadersOfEarlierSessionsNameTheTimeColumnUtime) {
  const fs::path s = copy("legacy");
  for (const auto& e : fs::directory_iterator(s / "csv")) {
    std::string text = slurp(e.path());
    ASSERT_EQ(text.compare(0, 9, "utime_us,"), 0) << e.path();
    write_bytes(e.path(), "utime" + text.substr(8));
  }
  CliResult r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr(s.string() + ": note: csv/ headers name the time column 'utime' (written before "
                                            "2026-12-25; now 'utime_us')"));
  std::string imu = slurp(s / "csv" / "BWS_IMU.csv");
  write_bytes(s / "csv" / "BWS_IMU.csv", "time" + imu.substr(5));
  r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr(s.string() + ": csv/BWS_IMU.csv header differs from the imu_sample_t columns"));
}

TEST_F(SessionsCli, AppendedUnknownChannelIsANoteNotAnError) {
  const fs::path s = copy("unknown");
  std::string log = slurp(s / "events.lcmlog");
  const auto off = event_offsets(log);
  std::string ev;
  auto put = [&](uint64_t v, int n) {
    for (int i = n - 1; i >= 0; --i) ev += static_cast<char>((v >> (8 * i)) & 0xFF);
  };
  put(0xEDA1DA01u, 4);
  put(be(log, off.back() + 4, 8) + 1, 8);  // next event number
  put(be(log, off.back() + 12, 8), 8);     // same timestamp as the last event
  put(3, 4);
  put(5, 4);
  ev += "FOOhello";
  write_bytes(s / "events.lcmlog", log + ev);
  const CliResult r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr(s.string() + ": note: unknown channel 'FOO' (1 event)\n"));
  EXPECT_THAT(r.out, HasSubstr(s.string() + ": ok ("));
  const CliResult e = run("export " + s.string() + " --csv --out " + (s.parent_path() / "x").string());
  EXPECT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(e.err, "bws export: note: unknown channel 'FOO' (1 event), not exported\n");
}

TEST_F(SessionsCli, RecordedInputHashesAreChecked) {
  const fs::path s = copy("hash");
  const fs::path proto = s.parent_path() / "walk.lua";
  write_bytes(proto, "-- a protocol\n");
  auto m = manifest(s);
  m["protocol"] = {{"path", proto.string()}, {"sha256", std::string(64, '0')}};
  write_bytes(s / "manifest.json", m.dump(2));
  CliResult r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr(s.string() + ": protocol " + proto.string() + " has sha256 "));
  EXPECT_THAT(r.out, HasSubstr(", the manifest records " + std::string(64, '0') + "\n"));
  // The file's real hash (from coreutils, not from bws) verifies.
  {
    FILE* p = ::popen(("sha256sum " + proto.string()).c_str(), "r");
    ASSERT_NE(p, nullptr);
    char hex[65] = {};
    ASSERT_EQ(std::fread(hex, 1, 64, p), 64u);
    ::pclose(p);
    m["protocol"]["sha256"] = std::string(hex);
  }
  write_bytes(s / "manifest.json", m.dump(2));
  r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 0) << r.out;
  fs::remove(proto);
  r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr(s.string() + ": warning: protocol " + proto.string() +
                               " is missing; its sha256 cannot be checked\n"));
}

TEST_F(SessionsCli, ExportCsvFromTheLogEqualsTheSessionCsvByteForByte) {
  const fs::path s = copy("export");
  const fs::path out = s.parent_path() / "csv_out";
  const CliResult r = run("export " + s.string() + " --csv --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  int files = 0;
  for (const auto& f : fs::directory_iterator(s / "csv")) {
    ++files;
    const fs::path e = out / f.path().filename();
    ASSERT_TRUE(fs::exists(e)) << e;
    EXPECT_TRUE(slurp(f.path()) == slurp(e)) << f.path().filename() << " differs";
  }
  EXPECT_GT(files, 5);
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator{}), files);
  EXPECT_EQ(r.out.rfind(std::to_string(files) + " CSV files, ", 0), 0u) << r.out;
}

TEST_F(SessionsCli, ExportMotHasTheOpenSimHeaderAndTheValidJointAngles) {
  const fs::path s = copy("mot");
  const fs::path out = s.parent_path() / "joints.mot";
  const CliResult r = run("export " + s.string() + " --mot --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto mot = lines(slurp(out));
  const auto csv = lines(slurp(s / "csv" / "BWS_JOINTS.csv"));
  std::vector<std::vector<std::string>> valid;
  for (size_t i = 1; i < csv.size(); ++i) {
    auto c = split(csv[i], ',');
    if (c[13] == "1" && c[14] == "1") valid.push_back(c);
  }
  ASSERT_GT(valid.size(), 100u);
  ASSERT_EQ(mot.size(), 7 + valid.size());
  EXPECT_EQ(mot[0], manifest(s)["session_id"].get<std::string>());
  EXPECT_EQ(mot[1], "version=1");
  EXPECT_EQ(mot[2], "nRows=" + std::to_string(valid.size()));
  EXPECT_EQ(mot[3], "nColumns=13");
  EXPECT_EQ(mot[4], "inDegrees=yes");
  EXPECT_EQ(mot[5], "endheader");
  EXPECT_EQ(mot[6],
            "time\thip_flexion_r\thip_adduction_r\thip_rotation_r\tknee_angle_r\tknee_adduction_r\tknee_rotation_r"
            "\thip_flexion_l\thip_adduction_l\thip_rotation_l\tknee_angle_l\tknee_adduction_l\tknee_rotation_l");
  // CSV columns: utime_us, hip_deg_<side>_<angle> (1..6), knee_deg_<side>_<angle> (7..12).
  for (size_t i = 0; i < valid.size(); ++i) {
    const auto row = split(mot[7 + i], '\t');
    ASSERT_EQ(row.size(), 13u) << mot[7 + i];
    EXPECT_NEAR(std::stod(row[0]), std::stod(valid[i][0]) * 1e-6, 1e-9);
    for (int side = 0; side < 2; ++side) {
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(std::stod(row[1 + 6 * side + a]), std::stod(valid[i][1 + 3 * side + a]), 1e-9) << i;
        EXPECT_NEAR(std::stod(row[4 + 6 * side + a]), std::stod(valid[i][7 + 3 * side + a]), 1e-9) << i;
      }
    }
  }
}

TEST_F(SessionsCli, UsageAndMissingInputErrors) {
  CliResult r = run("sessions verify");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws sessions verify: missing SESSION... (see --help)\n");
  r = run("sessions verify /nonexistent/s1");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, "/nonexistent/s1: no such session folder or log file\n");
  r = run("export " + source_->string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws export: give exactly one of --csv or --mot\n");
  r = run("export /nonexistent/s1 --csv");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bws export: /nonexistent/s1: no such session folder or log file\n");
  r = run("sessions frob");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws sessions: unknown subcommand 'frob' (list, verify)\n");
  for (const char* c : {"sessions list", "sessions verify", "export"}) {
    r = run(std::string(c) + " --help");
    EXPECT_EQ(r.code, 0) << c;
    EXPECT_THAT(r.out, HasSubstr(std::string("usage: bws ") + c)) << r.out;
  }
  EXPECT_THAT(run("--help").out, HasSubstr("sessions"));
}

TEST_F(SessionsCli, SeveralSessionsVerifyTogetherAndOneBadOneFailsTheRun) {
  const fs::path good = copy("multi_good"), bad = copy("multi_bad");
  fs::remove(bad / "csv" / "BWS_JOINTS.csv");
  const CliResult r = run("sessions verify " + good.string() + " " + bad.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr(good.string() + ": ok ("));
  EXPECT_THAT(r.out, HasSubstr(bad.string() + ": csv/BWS_JOINTS.csv is missing or unreadable\n"));
  EXPECT_THAT(r.out, Not(HasSubstr(bad.string() + ": ok")));
}
