// Capture against file systems that refuse data (issue 6, Bad input): a disk
// that fills up during a real-time lift session, and a session folder that
// cannot be written. These run as root, so file permissions prove nothing:
// each case mounts its own tmpfs inside a private mount namespace
// (`unshare -m`), runs the real `bws simulate` there and copies what the
// session left out before the namespace (and its mount) goes away.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "session/capture/session_probe.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace bws_capture_test;
using ::testing::EndsWith;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

struct NsRun {
  int code = -1;        // bws's exit code
  std::string out, err;  // bws's stdout / stderr
};

// In a private mount namespace: mount a tmpfs of `size` on mnt (remounted
// read-only if ro), run bws with `args` (the token @MNT replaced by mnt), then
// copy the tmpfs's content to copy/. Fails the test, naming the reason, if the
// namespace or the mount is not allowed.
NsRun run_in_namespace(const fs::path& work, const std::string& size, bool ro, const std::string& args) {
  const fs::path mnt = work / "mnt", copy = work / "copy";
  fs::create_directories(mnt);
  fs::create_directories(copy);
  std::string bws_args = args;
  for (size_t at; (at = bws_args.find("@MNT")) != std::string::npos;) bws_args.replace(at, 4, mnt.string());
  // $1 mnt, $2 copy, $3 work, $4 size, $5 ro; the bws command line follows.
  const std::string script =
      "mount -t tmpfs -o size=$4 bws-capture-test \"$1\" 2>\"$3/mount.err\" || exit 90\n"
      "if [ \"$5\" = ro ]; then mount -o remount,ro \"$1\" 2>\"$3/mount.err\" || exit 90; fi\n"
      "shift 5\n"
      "\"$@\" >\"" + (work / "stdout").string() + "\" 2>\"" + (work / "stderr").string() + "\"\n"
      "echo $? >\"" + (work / "rc").string() + "\"\n"
      "cp -a \"" + mnt.string() + "\"/. \"" + copy.string() + "\"/\n";
  std::vector<std::string> argv = {"/usr/bin/unshare", "-m", "--propagation", "private", "/bin/sh", "-c", script,
                                   "sh", mnt.string(), copy.string(), work.string(), size, ro ? "ro" : "rw",
                                   BWS_BINARY};
  std::istringstream words(bws_args);
  for (std::string w; words >> w;) argv.push_back(w);
  const pid_t pid = spawn(argv, work / "ns.out", work / "ns.err");
  int status = 0;
  ::waitpid(pid, &status, 0);
  const int ns_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (ns_code == 90 || !fs::exists(work / "rc")) {
    ADD_FAILURE() << "cannot mount a tmpfs in a private mount namespace (unshare -m needs root or CAP_SYS_ADMIN): "
                  << slurp(work / "ns.err") << slurp(work / "mount.err");
    return {};
  }
  NsRun r;
  r.code = std::stoi(slurp(work / "rc"));
  r.out = slurp(work / "stdout");
  r.err = slurp(work / "stderr");
  return r;
}

// A 512 KiB disk and a real-time lift session that writes ~150 kB/s: the disk
// fills after ~3 s of session time.
TEST(CaptureMounts, FullDiskIsAClearErrorTheLiftHoldsAndTheCapturedDataStays) {
  bws::test::TempDir tmp;
  const fs::path work = tmp.path();
  const NsRun r = run_in_namespace(work, "512k", false,
                                   "simulate --realtime --lift constant --duration 12 --seed 5 --out @MNT");
  if (r.code < 0) return;
  const fs::path session = session_folder(work / "copy");
  ASSERT_FALSE(session.empty()) << r.err;
  const std::string in_ns = (work / "mnt" / session.filename()).string();  // the path bws saw

  // One line, naming the file and the reason, and the state the lift went to.
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_THAT(r.err, StartsWith("bws simulate: capture failed: cannot write " + in_ns + "/"));
  EXPECT_THAT(r.err, HasSubstr(": No space left on device; the lift is in hold\n"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_THAT(r.out, Not(HasSubstr(in_ns))) << "a failed session must not print its folder as a result";

  // What was captured before the disk filled: the log reads, with at most a
  // torn last event, and fills the disk up to the manifest's reserve.
  const LogCheck c = check_log(session / "events.lcmlog");
  EXPECT_TRUE(c.other_issues.empty()) << c.other_issues.front();
  EXPECT_LE(c.truncated, 1);
  EXPECT_GT(c.last_utime, 1000000) << "the disk filled later than 1 s into the session: " << c.events << " events";
  uintmax_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(session))
    if (e.is_regular_file()) bytes += e.file_size();
  EXPECT_GT(bytes, 400u * 1024u) << "of a 512 KiB disk";
  EXPECT_FALSE(fs::exists(session / "manifest.reserve")) << "the reserve is released for the final manifest";

  // The final manifest: complete, naming the error, and the lift in hold.
  nlohmann::json m;
  ASSERT_NO_THROW(m = read_manifest(session / "manifest.json"));
  const std::string error = r.err.substr(std::string("bws simulate: capture failed: ").size(),
                                         r.err.find("; the lift") - std::string("bws simulate: capture failed: ").size());
  EXPECT_EQ(m.value("outcome", ""), "error: " + error);
  EXPECT_EQ(m["lift"].value("final_safety_state", ""), "hold");
  // Nothing flushed is lost: the manifest's last_utime is the last message the
  // writer took before the failing write; everything up to its last flush, at
  // most one flush interval (50 ms) earlier, is in the log.
  const int64_t taken = m.value("last_utime", int64_t{-1});
  EXPECT_GE(c.last_utime, taken - 50000) << "the writer took messages up to " << taken << " us";
  EXPECT_LE(c.last_utime, taken);
  std::printf("[ figure ] full disk: 512 KiB tmpfs filled at session time %.3f s; log readable to %.3f s "
              "(%lld events, %d torn); %ju bytes on the disk; error: %s",
              1e-6 * static_cast<double>(taken), 1e-6 * static_cast<double>(c.last_utime),
              static_cast<long long>(c.events), c.truncated, bytes, r.err.c_str());
}

TEST(CaptureMounts, ReadOnlySessionFolderIsRefusedBeforeAnythingMoves) {
  bws::test::TempDir tmp;
  const fs::path work = tmp.path();
  const std::string mnt = (work / "mnt").string();
  const NsRun r = run_in_namespace(work, "1m", true, "simulate --lift constant --duration 5 --seed 5 --out @MNT");
  if (r.code < 0) return;
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, StartsWith("bws simulate: cannot create session folder " + mnt + "/sim-"));
  EXPECT_THAT(r.err, EndsWith("-seed5: Read-only file system\n"));
  EXPECT_EQ(r.out, "") << "nothing ran: no calibration, no lift, no summary";
  EXPECT_TRUE(fs::is_empty(work / "copy"));
}

TEST(CaptureMounts, ReadOnlyOutputParentIsRefusedNamingThePath) {
  bws::test::TempDir tmp;
  const fs::path work = tmp.path();
  const std::string mnt = (work / "mnt").string();
  const NsRun r = run_in_namespace(work, "1m", true, "simulate --lift constant --duration 5 --out @MNT/sessions/day1");
  if (r.code < 0) return;
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bws simulate: cannot create session output folder " + mnt + "/sessions/day1: Read-only file system\n");
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(fs::is_empty(work / "copy"));
}

}  // namespace
