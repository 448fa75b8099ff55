// Protocol approval: approve then verify, and each way a record can fail to
// verify (status and the message naming the file), the canonical string the
// signature covers, and the clinic and require-verifier checks.
#include "approval/approval.hpp"
#include "approval/crypto.hpp"
#include "approval/record.hpp"
#include "approval_fixture.hpp"
#include "core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>

using namespace bws;
using namespace bws::approval;
using namespace approval_test;
using ::testing::HasSubstr;

namespace {

constexpr const char* kDate = "2026-12-17T05:30:00Z";

ApproveOptions options(const fs::path& key) {
  ApproveOptions o;
  o.secret_key = key;
  o.signer = "test-key";
  o.date_utc = kDate;
  return o;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Re-signs an edited record with `key` (the way a forger or a buggy tool would write one).
void write_signed(const fs::path& file, ApprovalRecord r, const SecretKey& key) {
  const Signature s = sign(canonical_string(r), key);
  r.signature = base64_encode(s.data(), s.size());
  write(file, record_json(r));
}

}  // namespace

using Approval = Repo;

TEST_F(Approval, ApproveThenVerify) {
  const ApprovalRecord r = approve(root, protocol(), options(test_key()));
  EXPECT_EQ(r.protocol.path, "protocols/walk.lua");
  EXPECT_EQ(r.protocol.sha256, sha256_hex(slurp(protocol())));
  ASSERT_EQ(r.modules.size(), 2u);  // gait.phases directly, util directly and through gait.phases
  EXPECT_EQ(r.modules[0].name, "gait.phases");
  EXPECT_EQ(r.modules[0].path, "scripts/lib/gait/phases.lua");
  EXPECT_EQ(r.modules[1].name, "util");
  EXPECT_EQ(r.modules[1].sha256, sha256_hex(slurp(root / "scripts/lib/util.lua")));
  EXPECT_FALSE(r.model.has_value());
  ASSERT_TRUE(fs::exists(record()));
  EXPECT_EQ(parse_record(slurp(record()), "walk.json").signature, r.signature);

  const VerifyResult v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::Verified) << v.message;
  EXPECT_EQ(v.message, "protocols/walk.lua: approved by test-key on 2026-12-17T05:30:00Z (2 modules)");
  EXPECT_EQ(approved_modules(root, protocol()).at("util"), r.modules[1].sha256);
  EXPECT_EQ(static_cast<int>(VerifyStatus::Verified), 0);
}

TEST_F(Approval, NoRecord) {
  const VerifyResult v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::NoRecord);
  EXPECT_EQ(v.message, "protocols/walk.lua: no approval record (protocols/approvals/walk.json)");
  EXPECT_EQ(static_cast<int>(v.status), 1);
  EXPECT_EQ(error_of([&] { approved_modules(root, protocol()); }), v.message);
}

TEST_F(Approval, ProtocolChangedByOneByte) {
  approve(root, protocol(), options(test_key()));
  std::string text = slurp(protocol());
  text[text.find("0.6") + 2] = '7';  // speed(0.6) -> speed(0.7): one byte
  write(protocol(), text);
  const VerifyResult v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::HashMismatch);
  EXPECT_EQ(static_cast<int>(v.status), 2);
  EXPECT_THAT(v.message, HasSubstr("protocol protocols/walk.lua changed since approval: sha256 " + sha256_hex(text)));
}

TEST_F(Approval, RequiredModuleChanged) {
  approve(root, protocol(), options(test_key()));
  write(root / "scripts/lib/util.lua", slurp(root / "scripts/lib/util.lua") + " ");
  const VerifyResult v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::HashMismatch);
  EXPECT_THAT(v.message, HasSubstr("protocols/walk.lua: module util scripts/lib/util.lua changed since approval"));
}

TEST_F(Approval, RequiredModuleDeleted) {
  approve(root, protocol(), options(test_key()));
  fs::remove(root / "scripts/lib/gait/phases.lua");
  const VerifyResult v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::HashMismatch);
  EXPECT_THAT(v.message, HasSubstr("module gait.phases scripts/lib/gait/phases.lua is missing"));
}

TEST_F(Approval, NewRequireNotInRecord) {
  approve(root, protocol(), options(test_key()));
  write(root / "scripts/lib/extra.lua", "return {}\n");
  write(protocol(), slurp(protocol()) + "local extra = require(\"extra\")\n");
  const VerifyResult v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::HashMismatch);
  EXPECT_EQ(v.message,
            "protocols/walk.lua: requires module 'extra' (scripts/lib/extra.lua), which the approval record does not list");
}

TEST_F(Approval, RecordThatOmitsARequiredModule) {
  // Validly signed but incomplete (e.g. written by an older tool): the
  // unlisted module is named even though every listed hash matches.
  ApprovalRecord r = approve(root, protocol(), options(test_key()));
  r.modules.erase(r.modules.begin());  // drop gait.phases
  write_signed(record(), r, load_secret_key(test_key()));
  const VerifyResult v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::HashMismatch);
  EXPECT_THAT(v.message, HasSubstr("requires module 'gait.phases' (scripts/lib/gait/phases.lua), which the approval record does not list"));
}

TEST_F(Approval, PinnedModelAndDeviceChanged) {
  ApproveOptions o = options(test_key());
  o.model = root / "models/m.bwsm";
  o.device_config = root / "devices/lift.json";
  const ApprovalRecord r = approve(root, protocol(), o);
  ASSERT_TRUE(r.model && r.device_config);
  EXPECT_EQ(r.model->path, "models/m.bwsm");
  EXPECT_EQ(r.device_config->path, "devices/lift.json");
  EXPECT_EQ(verify(root, protocol()).status, VerifyStatus::Verified);

  write(root / "devices/lift.json", "{\"name\": \"lift2\"}\n");
  VerifyResult v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::HashMismatch);
  EXPECT_THAT(v.message, HasSubstr("protocols/walk.lua: device config devices/lift.json changed since approval"));

  write(root / "models/m.bwsm", "model bytes!\n");
  v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::HashMismatch);
  EXPECT_THAT(v.message, HasSubstr("protocols/walk.lua: model models/m.bwsm changed since approval: sha256 " +
                                   sha256_hex("model bytes!\n") + ", approved " + r.model->sha256));
}

TEST_F(Approval, TamperedSignature) {
  approve(root, protocol(), options(test_key()));
  ApprovalRecord r = parse_record(slurp(record()), "walk.json");
  r.signature[5] = r.signature[5] == 'A' ? 'B' : 'A';
  write(record(), record_json(r));
  VerifyResult v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::BadSignature);
  EXPECT_EQ(static_cast<int>(v.status), 3);
  EXPECT_EQ(v.message, "protocols/approvals/walk.json: signature does not verify with protocols/keys/test-key.pub");

  // A signed field edited without re-signing (the date) is caught the same way.
  approve(root, protocol(), options(test_key()));
  std::string text = slurp(record());
  text.replace(text.find(kDate), 4, "2025");
  write(record(), text);
  v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::BadSignature);
  EXPECT_THAT(v.message, HasSubstr("signature does not verify"));
}

TEST_F(Approval, SignerNotInKeys) {
  // A key pair that exists but is not published in protocols/keys/.
  const fs::path elsewhere = root / "private";
  fs::create_directories(elsewhere);
  const KeyPair other = generate_key_pair();
  write_key_pair(elsewhere, "intruder", other);

  ApprovalRecord r = approve(root, protocol(), options(test_key()));
  r.signer = "intruder";
  write_signed(record(), r, other.secret_key);
  VerifyResult v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::BadSignature);
  EXPECT_EQ(v.message,
            "protocols/approvals/walk.json: signer 'intruder' has no public key in protocols/keys/ (protocols/keys/intruder.pub)");

  // Claiming to be test-key while signing with another key.
  r.signer = "test-key";
  write_signed(record(), r, other.secret_key);
  v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::BadSignature);
  EXPECT_THAT(v.message, HasSubstr("signature does not verify with protocols/keys/test-key.pub"));

  // approve refuses both mistakes before writing anything.
  ApproveOptions o = options(elsewhere / "intruder.key");
  o.signer = "intruder";
  EXPECT_THAT(error_of([&] { approve(root, protocol(), o); }),
              HasSubstr("signer 'intruder' has no public key " + (root / "protocols/keys/intruder.pub").string()));
  o.signer = "test-key";
  EXPECT_THAT(error_of([&] { approve(root, protocol(), o); }),
              HasSubstr("intruder.key: this secret key does not belong to "));
}

TEST_F(Approval, MalformedRecord) {
  write(record(), "{\n  \"format\": \"bws-approval-1\",\n  \"protocol\": {\"path\": \"x\"\n}\n");
  VerifyResult v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::BadSignature);
  EXPECT_THAT(v.message, HasSubstr("protocols/approvals/walk.json: malformed approval record: "));
  EXPECT_THAT(v.message, HasSubstr("line 5, column 1"));

  approve(root, protocol(), options(test_key()));
  std::string text = slurp(record());
  text.replace(text.find("\"signer\""), 8, "\"signor\"");
  write(record(), text);
  v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::BadSignature);
  EXPECT_EQ(v.message, "protocols/approvals/walk.json: malformed approval record: unknown key signor");

  text = slurp(record());
  text.replace(text.find("\"signor\": \"test-key\""), 20, "\"signer\": \"../x\"");
  write(record(), text);
  EXPECT_EQ(verify(root, protocol()).message,
            "protocols/approvals/walk.json: malformed approval record: signer '../x' must match [A-Za-z0-9_-]{1,64}");
}

TEST_F(Approval, RecordOfAnotherFileWithTheSameStem) {
  approve(root, protocol(), options(test_key()));
  write(root / "protocols/other/walk.lua", slurp(protocol()));
  const VerifyResult v = verify(root, root / "protocols/other/walk.lua");
  EXPECT_EQ(v.status, VerifyStatus::NoRecord);
  EXPECT_EQ(v.message,
            "protocols/other/walk.lua: no approval record (protocols/approvals/walk.json approves protocols/walk.lua)");
}

TEST_F(Approval, ApproveRefusesWhatItCannotPin) {
  write(protocol(), "local name = \"util\"\n\nlocal m = require(name)\n");
  EXPECT_EQ(error_of([&] { approve(root, protocol(), options(test_key())); }),
            "protocols/walk.lua:3: require needs a string literal module name (require \"name\") so the approval can pin it");
  write(protocol(), "local m = require \"missing.mod\"\n");
  EXPECT_EQ(error_of([&] { approve(root, protocol(), options(test_key())); }),
            "protocols/walk.lua:1: require \"missing.mod\": no module file scripts/lib/missing/mod.lua");
  // A non-literal require inside a module is named at the module's line.
  write(protocol(), "local m = require \"util\"\n");
  write(root / "scripts/lib/util.lua", "return require(\"gait.\" .. \"phases\")\n");
  EXPECT_EQ(error_of([&] { approve(root, protocol(), options(test_key())); }),
            "scripts/lib/util.lua:1: require needs a string literal module name (require \"name\") so the approval can pin it");
  EXPECT_FALSE(fs::exists(record()));
  write(root / "outside.lua", "return 1\n");
  EXPECT_THAT(error_of([&] { approve(root / "protocols", root / "outside.lua", options(test_key())); }),
              HasSubstr("outside.lua: protocol is not inside the repository root"));
}

TEST_F(Approval, ClinicCheck) {
  ApproveOptions o = options(test_key());
  o.model = root / "models/m.bwsm";
  approve(root, protocol(), o);
  ClinicCheck c = check_for_clinic(root, protocol(), root / "models/m.bwsm", "");
  EXPECT_TRUE(c.allowed) << c.message;
  EXPECT_EQ(c.status, VerifyStatus::Verified);
  EXPECT_EQ(c.modules.size(), 2u);
  EXPECT_EQ(c.modules.at("gait.phases"), sha256_hex(slurp(root / "scripts/lib/gait/phases.lua")));

  write(root / "models/other.bwsm", "another model\n");
  c = check_for_clinic(root, protocol(), root / "models/other.bwsm", "");
  EXPECT_FALSE(c.allowed);
  EXPECT_EQ(c.status, VerifyStatus::HashMismatch);
  EXPECT_EQ(c.message, "protocols/walk.lua: model " + (root / "models/other.bwsm").string() + " has sha256 " +
                           sha256_hex("another model\n") + ", the approval pins sha256 " +
                           sha256_hex("model bytes\n") + " (models/m.bwsm)");
  EXPECT_TRUE(c.modules.empty());

  c = check_for_clinic(root, protocol(), "", "");
  EXPECT_FALSE(c.allowed);
  EXPECT_THAT(c.message, HasSubstr("the approval pins model models/m.bwsm"));
  EXPECT_THAT(c.message, HasSubstr("but the run names none"));

  write(protocol(), slurp(protocol()) + "\n");
  c = check_for_clinic(root, protocol(), root / "models/m.bwsm", "");
  EXPECT_FALSE(c.allowed);
  EXPECT_EQ(c.status, VerifyStatus::HashMismatch);
}

TEST_F(Approval, RequireVerifierRefusesChangedBytes) {
  approve(root, protocol(), options(test_key()));
  const auto modules = approved_modules(root, protocol());
  const std::string util = slurp(root / "scripts/lib/util.lua");
  EXPECT_EQ(error_of([&] { check_module_bytes(modules, "util", util); }), "");
  EXPECT_EQ(error_of([&] { check_module_bytes(modules, "util", util + "x"); }),
            "require \"util\": module changed since approval: sha256 " + sha256_hex(util + "x") + ", approved " +
                sha256_hex(util));
  EXPECT_EQ(error_of([&] { check_module_bytes(modules, "extra", "return {}"); }),
            "require \"extra\": module is not in the approval record");
}

TEST_F(Approval, FindRepoRoot) {
  EXPECT_EQ(fs::weakly_canonical(find_repo_root(protocol())), fs::weakly_canonical(root));
  write(root / "protocols/deep/er/p.lua", "");
  EXPECT_EQ(fs::weakly_canonical(find_repo_root(root / "protocols/deep/er/p.lua")), fs::weakly_canonical(root));
  EXPECT_THAT(error_of([] { find_repo_root("/p.lua"); }),
              HasSubstr("/p.lua: no repository root (a folder holding protocols/ and scripts/) above this file"));
}

// The signed bytes. Changing them invalidates every record ever signed, so
// this golden must only change together with kRecordFormat.
TEST(ApprovalRecord, CanonicalStringGolden) {
  ApprovalRecord r;
  r.protocol = {"protocols/walk.lua", std::string(64, 'a')};
  r.modules = {{"gait.phases", "scripts/lib/gait/phases.lua", std::string(64, 'b')},
               {"util", "scripts/lib/util.lua", std::string(64, 'c')}};
  r.model = PinnedFile{"engine/estimation/models/default.bwsm", std::string(64, 'd')};
  r.device_config = PinnedFile{"hardware/devices/reference_lift.json", std::string(64, 'e')};
  r.signer = "test-key";
  r.date_utc = "2026-12-17T05:30:00Z";
  EXPECT_EQ(canonical_string(r),
            "bws-approval-1\n"
            "protocol protocols/walk.lua aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\n"
            "module gait.phases scripts/lib/gait/phases.lua bbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbb\n"
            "module util scripts/lib/util.lua cccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccc\n"
            "model engine/estimation/models/default.bwsm dddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddd\n"
            "device_config hardware/devices/reference_lift.json eeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeeee\n"
            "signer test-key\n"
            "date 2026-12-17T05:30:00Z\n");
  r.model.reset();
  r.device_config.reset();
  r.modules.clear();
  EXPECT_EQ(canonical_string(r),
            "bws-approval-1\nprotocol protocols/walk.lua aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\n"
            "signer test-key\ndate 2026-12-17T05:30:00Z\n");
  // JSON round trip keeps every signed field.
  const ApprovalRecord back = parse_record(record_json(r), "r.json");
  EXPECT_EQ(canonical_string(back), canonical_string(r));
}

TEST(ApprovalRecord, FieldsTheCanonicalFormCannotCarry) {
  ApprovalRecord r;
  r.protocol = {"protocols/my walk.lua", std::string(64, 'a')};
  r.signer = "test-key";
  r.date_utc = "2026-12-17T05:30:00Z";
  EXPECT_EQ(error_of([&] { canonical_string(r); }),
            "protocol path 'protocols/my walk.lua' contains whitespace or a control character, which the canonical form cannot hold");
  r.protocol.path = "protocols/walk.lua";
  r.protocol.sha256 = std::string(64, 'A');
  EXPECT_THAT(error_of([&] { canonical_string(r); }), HasSubstr("must be 64 lower-case hex digits"));
  r.protocol.sha256 = std::string(64, 'a');
  r.date_utc = "2026-13-17T05:30:00Z";
  EXPECT_EQ(error_of([&] { canonical_string(r); }),
            "date_utc '2026-13-17T05:30:00Z' must be UTC ISO 8601, YYYY-MM-DDTHH:MM:SSZ");
  r.date_utc = "2026-12-17T05:30:00Z";
  r.modules = {{"b", "scripts/lib/b.lua", std::string(64, 'b')}, {"a", "scripts/lib/a.lua", std::string(64, 'a')}};
  EXPECT_THAT(error_of([&] { canonical_string(r); }), HasSubstr("modules must be sorted by name"));
  EXPECT_TRUE(valid_utc_date(utc_now()));
}

// Records signed by a trusted key that pin nothing the session runs: a module
// pinned at another file, a model path that climbs out of the repository.
// (Written the way a buggy tool would; approve() never writes them.)
TEST_F(Approval, ARecordPinningAModuleAtAnotherFileOrAPathOutsideTheRootDoesNotVerify) {
  ApprovalRecord r = approve(root, protocol(), options(test_key()));
  ASSERT_FALSE(r.modules.empty());
  const SecretKey key = load_secret_key(test_key());

  ApprovalRecord moved = r;
  moved.modules[0].path = "protocols/walk.lua";
  moved.modules[0].sha256 = r.protocol.sha256;
  write_signed(record(), moved, key);
  VerifyResult v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::HashMismatch);
  EXPECT_EQ(v.message, "protocols/approvals/walk.json: module '" + r.modules[0].name +
                           "' is pinned at protocols/walk.lua, but require '" + r.modules[0].name + "' loads " +
                           r.modules[0].path);

  ApprovalRecord escaping = r;
  escaping.model = PinnedFile{"../../../etc/hostname", std::string(64, '0')};
  write_signed(record(), escaping, key);
  v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::HashMismatch);
  EXPECT_EQ(v.message, "protocols/walk.lua: model is pinned at ../../../etc/hostname, which leaves the repository (a "
                       "file outside it is pinned by its absolute path)");
}

// A record that is a symbolic link out of the root is named where it lies.
TEST_F(Approval, ARecordThatLinksOutOfTheRootIsNamedWhereItLies) {
  approve(root, protocol(), options(test_key()));
  fs::remove(record());
  fs::create_symlink("/etc/hostname", record());
  const VerifyResult v = verify(root, protocol());
  EXPECT_EQ(v.status, VerifyStatus::BadSignature);
  EXPECT_THAT(v.message, HasSubstr("protocols/approvals/walk.json: malformed approval record"));
}
