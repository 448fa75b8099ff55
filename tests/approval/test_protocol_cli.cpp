// `bws protocol` through the real binary: keygen, approve, and verify's exit
// codes 0/1/2/3 with one-line messages, in a throw-away repository copy.
#include "cli_runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <sys/stat.h>

using namespace bws_cli;
using ::testing::HasSubstr;
using ::testing::StartsWith;

namespace {

fs::path source_dir() {
  const char* src = std::getenv("BWS_SOURCE_DIR");
  return src ? fs::path(src) : fs::path(".");
}

// A repository with one protocol requiring one module, and the test key.
fs::path make_repo(const std::string& name) {
  const fs::path root = fresh_dir(name);
  fs::create_directories(root / "protocols/keys");
  for (const char* f : {"test-key.key", "test-key.pub"})
    fs::copy_file(source_dir() / "tests/approval/keys" / f, root / "protocols/keys" / f);
  write(root / "scripts/lib/util.lua", "return {}\n");
  write(root / "protocols/walk.lua", "local util = require \"util\"\n");
  return root;
}

}  // namespace

TEST(ProtocolCli, HelpAndUsage) {
  for (const char* c : {"approve", "verify", "keygen"}) {
    const CliResult r = run(std::string("protocol ") + c + " --help");
    EXPECT_EQ(r.code, 0) << c;
    EXPECT_THAT(r.out, StartsWith(std::string("usage: bws protocol ") + c));
  }
  EXPECT_EQ(run("protocol --help").code, 0);
  CliResult r = run("protocol frob");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws protocol: unknown subcommand 'frob' (approve, verify, keygen)\n");
  r = run("protocol approve x.lua");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws protocol approve: --key PATH_OR_NAME is required\n");
}

TEST(ProtocolCli, ApproveVerifyAndEachFailure) {
  const fs::path root = make_repo("protocol_verify");
  const std::string walk = (root / "protocols/walk.lua").string();

  CliResult r = run("protocol verify " + walk);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bws protocol verify: no record: protocols/walk.lua: no approval record (protocols/approvals/walk.json)\n");

  r = run("protocol approve " + walk + " --key test-key");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("protocols/walk.lua: approved by test-key on "));
  EXPECT_THAT(r.out, HasSubstr("(1 module)"));
  EXPECT_EQ(last_line(r.out), (root / "protocols/approvals/walk.json").string());

  r = run("protocol verify " + walk);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("protocols/walk.lua: approved by test-key on "));

  write(root / "scripts/lib/util.lua", "return {} \n");
  r = run("protocol verify " + walk);
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, StartsWith("bws protocol verify: hash mismatch: protocols/walk.lua: module util scripts/lib/util.lua changed"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  write(root / "scripts/lib/util.lua", "return {}\n");
  EXPECT_EQ(run("protocol verify " + walk).code, 0);

  std::string record = slurp(root / "protocols/approvals/walk.json");
  record.replace(record.find("\"signer\": \"test-key\""), 20, "\"signer\": \"nobody\"");
  write(root / "protocols/approvals/walk.json", record);
  r = run("protocol verify " + walk);
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(r.err,
            "bws protocol verify: bad signature: protocols/approvals/walk.json: signer 'nobody' has no public key in "
            "protocols/keys/ (protocols/keys/nobody.pub)\n");
  fs::remove_all(root);
}

TEST(ProtocolCli, ApprovePinsModelAndRefusesNonLiteralRequire) {
  const fs::path root = make_repo("protocol_approve");
  write(root / "m.bwsm", "model\n");
  const std::string walk = (root / "protocols/walk.lua").string();
  CliResult r = run("protocol approve " + walk + " --key " + (root / "protocols/keys/test-key.key").string() +
                    " --model " + (root / "m.bwsm").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("model pinned"));
  write(root / "m.bwsm", "model2\n");
  r = run("protocol verify " + walk);
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("protocols/walk.lua: model m.bwsm changed since approval"));

  write(root / "protocols/walk.lua", "local n = 'util'\nlocal util = require(n)\n");
  r = run("protocol approve " + walk + " --key test-key");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err,
            "bws protocol: protocols/walk.lua:2: require needs a string literal module name (require \"name\") so the "
            "approval can pin it\n");

  r = run("protocol verify /nonexistent/dir/p.lua");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("/nonexistent/dir/p.lua: no repository root"));
  fs::remove_all(root);
}

TEST(ProtocolCli, Keygen) {
  const fs::path dir = fresh_dir("protocol_keygen");
  CliResult r = run("protocol keygen lab-1 --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, (dir / "lab-1.key").string() + "\n" + (dir / "lab-1.pub").string() + "\n");
  struct stat st {};
  ASSERT_EQ(::stat((dir / "lab-1.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(slurp(dir / "lab-1.key").size(), 89u);  // 88 base64 characters for 64 bytes, and a newline
  r = run("protocol keygen lab-1 --out " + dir.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("lab-1.key: already exists, refusing to overwrite a key"));
  r = run("protocol keygen 'a b' --out " + dir.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws protocol keygen: NAME must match [A-Za-z0-9_-]{1,64}, got 'a b'\n");
  fs::remove_all(dir);
}
