#pragma once
// Protocol approval: sign a protocol file together with every scripts/lib
// module it requires (and optionally the model and device config it must run
// with), and verify that nothing changed by one byte since. The clinic
// (`bws run --clinic`) runs only files that verify. docs/approval.md.
//
// Every function takes the repository root (the folder holding protocols/ and
// scripts/): records live in <root>/protocols/approvals/, and public keys are
// trusted only from <root>/protocols/keys/.

#include "approval/record.hpp"

#include <filesystem>
#include <map>
#include <string>

namespace bws::approval {

namespace fs = std::filesystem;

// Values are the `bws protocol verify` exit codes.
enum class VerifyStatus : int { Verified = 0, NoRecord = 1, HashMismatch = 2, BadSignature = 3 };
const char* status_name(VerifyStatus status);

struct VerifyResult {
  VerifyStatus status = VerifyStatus::NoRecord;
  std::string message;    // one line, names the file that failed
  ApprovalRecord record;  // filled when the signature verified
};

struct ApproveOptions {
  fs::path secret_key;    // secret key file
  std::string signer;     // key name; its public key must be <root>/protocols/keys/<signer>.pub
  fs::path model;         // pinned when not empty
  fs::path device_config; // pinned when not empty
  std::string date_utc;   // YYYY-MM-DDTHH:MM:SSZ (the CLI passes utc_now())
};

// The first folder, from the protocol's own folder upwards, that holds both
// protocols/ and scripts/. Throws bws::Error naming the file if there is none.
fs::path find_repo_root(const fs::path& protocol);

// <root>/protocols/approvals/<stem>.json
fs::path record_path(const fs::path& repo_root, const fs::path& protocol);

// Scans, hashes, signs and writes the record (replacing an older one).
// Refuses (bws::Error) a protocol outside the root, a non-literal require
// (naming file:line), a missing module, a key that is not the signer's
// published key, and a model or device config that cannot be read.
ApprovalRecord approve(const fs::path& repo_root, const fs::path& protocol, const ApproveOptions& options);

// Never throws for what it finds in the record; throws bws::Error only when
// the protocol file itself cannot be read or lies outside the root.
VerifyResult verify(const fs::path& repo_root, const fs::path& protocol);

// What `bws run --clinic` asks before anything moves: the protocol verifies,
// and where the record pins a model or device config, the files the run will
// use are byte-for-byte those (an empty path = "none given" is refused when
// the record pins one).
struct ClinicCheck {
  bool allowed = false;
  VerifyStatus status = VerifyStatus::NoRecord;
  std::string message;
  std::map<std::string, std::string> modules;  // approved module name -> sha256, for the require verifier
};
ClinicCheck check_for_clinic(const fs::path& repo_root, const fs::path& protocol, const fs::path& model,
                             const fs::path& device_config);

// Module name -> sha256 of the verified record. Throws bws::Error with the
// verify message unless the protocol verifies.
std::map<std::string, std::string> approved_modules(const fs::path& repo_root, const fs::path& protocol);

// For the sandbox's require verifier, at load time: throws bws::Error unless
// `bytes` are exactly the approved module `name`.
void check_module_bytes(const std::map<std::string, std::string>& approved, const std::string& name,
                        const std::string& bytes);

}  // namespace bws::approval
