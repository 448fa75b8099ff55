// SessionWriter's disk reserve and sync thread (docs/capture.md, Durability):
// manifest.reserve holds space while the session runs and is released for the
// final manifest, so a writer that hit a full disk still records its error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "bws/gait_cycle_t.hpp"
#include "bws/joint_angles_t.hpp"
#include "session/capture/session_probe.hpp"
#include "session/capture/session_writer.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace bws_capture_test;
using bws::capture::SessionOptions;
using bws::capture::SessionWriter;
using ::testing::HasSubstr;
using ::testing::StartsWith;

SessionOptions options(const fs::path& out) {
  SessionOptions o;
  o.out_dir = out.string();
  o.seed = 7;
  o.start_utc = 1706702400;  // 2024-01-31T12:00:00Z
  return o;
}

TEST(WriterReserve, HeldWhileRunningAndGoneAfterFinish) {
  bws::test::TempDir tmp;
  SessionWriter w(options(tmp.path()));  // fsync on: the sync thread runs
  const fs::path reserve = fs::path(w.dir()) / "manifest.reserve";
  ASSERT_TRUE(fs::exists(reserve));
  EXPECT_EQ(fs::file_size(reserve), 16u * 1024u);
  bws::joint_angles_t j{};
  for (int k = 0; k < 500; ++k) {  // 5 s at 100 Hz: 100 flushes, each asking for an fsync
    j.utime = 10000LL * k;
    w.publish(j);
  }
  w.finish("completed", 1706702405);
  EXPECT_FALSE(fs::exists(reserve));
  const LogCheck c = check_log(fs::path(w.dir()) / "events.lcmlog");
  EXPECT_EQ(c.events, 500);
  EXPECT_EQ(c.truncated, 0);
  EXPECT_EQ(read_manifest(fs::path(w.dir()) / "manifest.json").value("outcome", ""), "completed");
}

TEST(WriterReserve, ZeroMeansNoReserve) {
  bws::test::TempDir tmp;
  SessionOptions o = options(tmp.path());
  o.manifest_reserve_bytes = 0;
  SessionWriter w(o);
  EXPECT_FALSE(fs::exists(fs::path(w.dir()) / "manifest.reserve"));
}

// A 64 KiB tmpfs in a private mount namespace (child process): fill it, let
// the writer go out of scope, and read the manifest it left. Without the
// reserve the final manifest cannot be written and stays "running".
TEST(WriterReserve, FullDiskStillGetsAFinalManifestNamingTheError) {
  bws::test::TempDir tmp;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (::unshare(CLONE_NEWNS) != 0 || ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
        ::mount("tmpfs", tmp.path().c_str(), "tmpfs", 0, "size=64k") != 0)
      ::_exit(90);
    std::string error;
    {
      SessionWriter w(options(tmp.path()));
      bws::gait_cycle_t c{};
      try {
        for (int k = 0; k < 1000; ++k) {  // ~1.7 kB each: far more than 64 KiB
          c.utime = 100000LL * k;
          w.publish(c);
        }
      } catch (const bws::Error& e) {
        error = e.what();
      }
    }  // destroyed after the error: releases the reserve, writes the manifest
    const fs::path s = tmp.path() / "sim-20240131T120000Z-seed7";
    std::string outcome;
    try {
      outcome = read_manifest(s / "manifest.json").value("outcome", "");
    } catch (const std::exception& e) {
      outcome = std::string("unreadable: ") + e.what();
    }
    // Copy out what the namespace's tmpfs holds, for the parent to check.
    std::ofstream(tmp.path().string() + ".report") << error << "\n" << outcome << "\n";
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_NE(WEXITSTATUS(status), 90) << "cannot mount a tmpfs in a private mount namespace (needs root)";
  const std::string report_path = tmp.path().string() + ".report";
  std::istringstream report(slurp(report_path));
  fs::remove(report_path);
  std::string error, outcome;
  std::getline(report, error);
  std::getline(report, outcome);
  const std::string dir = (tmp.path() / "sim-20240131T120000Z-seed7").string();
  EXPECT_THAT(error, StartsWith("cannot write " + dir + "/"));
  EXPECT_THAT(error, HasSubstr(": No space left on device"));
  EXPECT_EQ(outcome, "error: " + error);
}

}  // namespace
