// Key files and primitives: known-answer SHA-256 and base64, keygen file
// modes and refusals, sign/verify round trip.
#include "approval/crypto.hpp"
#include "approval_fixture.hpp"
#include "core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>

using namespace bws;
using namespace bws::approval;
using namespace approval_test;
using ::testing::HasSubstr;

TEST(ApprovalCrypto, KnownAnswers) {
  // FIPS 180-2 test vector.
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const uint8_t bytes[] = {'f', 'o', 'o', 'b', 'a'};
  EXPECT_EQ(base64_encode(bytes, 5), "Zm9vYmE=");  // RFC 4648 section 10
  uint8_t out[5];
  EXPECT_TRUE(base64_decode_exact("Zm9vYmE=", out, 5));
  EXPECT_FALSE(base64_decode_exact("Zm9vYmE", out, 5));     // unpadded is not ORIGINAL
  EXPECT_FALSE(base64_decode_exact("Zm9vYmE=x", out, 5));   // trailing text
  EXPECT_FALSE(base64_decode_exact("Zm9vYg==", out, 5));    // too short
}

TEST(ApprovalCrypto, RepositoryTestKeyIsAPair) {
  const fs::path keys = source_dir() / "tests/approval/keys";
  const SecretKey sk = load_secret_key(keys / "test-key.key");
  EXPECT_EQ(public_key_of(sk), load_public_key(keys / "test-key.pub"));
  const Signature s = sign("message", sk);
  EXPECT_TRUE(signature_valid("message", s, public_key_of(sk)));
  EXPECT_FALSE(signature_valid("messagE", s, public_key_of(sk)));
}

// The clinic trusts only protocols/keys/: the public test key must never be there,
// and no secret key may be (the approvers keep theirs outside the repository).
TEST(ApprovalCrypto, TheTrustedKeysHoldNoTestKeyAndNoSecretKey) {
  const fs::path trusted = source_dir() / "protocols/keys";
  ASSERT_TRUE(fs::is_directory(trusted));
  int public_keys = 0;
  for (const auto& e : fs::directory_iterator(trusted)) {
    const std::string name = e.path().filename().string();
    EXPECT_NE(e.path().extension(), ".key") << name << ": a secret key in the trusted key folder";
    EXPECT_NE(e.path().stem(), "test-key") << name;
    if (e.path().extension() == ".pub") ++public_keys;
  }
  EXPECT_GE(public_keys, 1) << "the shipped protocols' approver";
}

class Keygen : public Repo {};

TEST_F(Keygen, WritesAPairWithModesAndRefusesToOverwrite) {
  const fs::path dir = root / "out";
  fs::create_directories(dir);
  const KeyPair k = generate_key_pair();
  write_key_pair(dir, "alice", k);
  struct stat st {};
  ASSERT_EQ(::stat((dir / "alice.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(::stat((dir / "alice.pub").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
  EXPECT_EQ(load_secret_key(dir / "alice.key"), k.secret_key);
  EXPECT_EQ(load_public_key(dir / "alice.pub"), k.public_key);
  EXPECT_EQ(slurp(dir / "alice.pub").size(), 45u);  // 44 base64 characters and a newline

  try {
    write_key_pair(dir, "alice", generate_key_pair());
    FAIL() << "overwrote a key";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("alice.key: already exists, refusing to overwrite a key"));
  }
  EXPECT_EQ(load_secret_key(dir / "alice.key"), k.secret_key);
  try {
    write_key_pair(dir, "../evil", generate_key_pair());
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "key name '../evil' must match [A-Za-z0-9_-]{1,64}");
  }
}

TEST_F(Keygen, CorruptKeyFilesAreNamed) {
  write(root / "bad.pub", "not base64!\n");
  write(root / "short.key", "Zm9vYmE=\n");
  // A secret key whose public half was swapped for another key's.
  KeyPair a = generate_key_pair();
  const KeyPair b = generate_key_pair();
  std::copy(b.public_key.begin(), b.public_key.end(), a.secret_key.begin() + 32);
  write(root / "swapped.key", base64_encode(a.secret_key.data(), a.secret_key.size()) + "\n");
  const auto err = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(err([&] { load_public_key(root / "bad.pub"); }),
            (root / "bad.pub").string() + ": not a public key (expected base64 of 32 bytes)");
  EXPECT_EQ(err([&] { load_secret_key(root / "short.key"); }),
            (root / "short.key").string() + ": not a secret key (expected base64 of 64 bytes)");
  EXPECT_EQ(err([&] { load_secret_key(root / "swapped.key"); }),
            (root / "swapped.key").string() + ": corrupt secret key (its public half does not match its seed)");
  EXPECT_EQ(err([&] { load_secret_key(root / "none.key"); }), (root / "none.key").string() + ": cannot read secret key");
}
