#pragma once
// The approval record (protocols/approvals/<stem>.json) and the canonical byte
// string its Ed25519 signature covers. Format and canonical form: docs/approval.md.
//
// The signature is over the canonical string, not over the JSON text, so the
// JSON may be re-indented without invalidating it, and no JSON serialiser
// detail (key order, number or escape style) is part of what was signed.

#include <optional>
#include <string>
#include <vector>

namespace bws::approval {

inline constexpr const char* kRecordFormat = "bws-approval-1";

struct PinnedFile {
  std::string path;    // relative to the repository root if inside it, else absolute; '/'-separated
  std::string sha256;  // lower-case hex
};

struct ModuleEntry {
  std::string name;    // as written in require "name"
  std::string path;    // scripts/lib/...lua
  std::string sha256;
};

struct ApprovalRecord {
  PinnedFile protocol;
  std::vector<ModuleEntry> modules;  // kept sorted by name
  std::optional<PinnedFile> model;
  std::optional<PinnedFile> device_config;
  std::string signer;     // key name: protocols/keys/<signer>.pub
  std::string date_utc;   // YYYY-MM-DDTHH:MM:SSZ
  std::string signature;  // base64 of the 64-byte detached signature
};

// The bytes that are signed:
//   bws-approval-1\n
//   protocol <path> <sha256>\n
//   module <name> <path> <sha256>\n      (one per module, sorted by name)
//   model <path> <sha256>\n              (only when pinned)
//   device_config <path> <sha256>\n      (only when pinned)
//   signer <name>\n
//   date <date_utc>\n
// Throws bws::Error if a field could make the form ambiguous (see check_fields).
std::string canonical_string(const ApprovalRecord& record);

// Throws bws::Error "<what> ..." for a field the canonical form cannot carry
// unambiguously: a path with whitespace or control characters, a sha256 that
// is not 64 lower-case hex digits, a bad signer or module name, a date that is
// not YYYY-MM-DDTHH:MM:SSZ, or modules not sorted/unique by name.
void check_fields(const ApprovalRecord& record);

// Pretty JSON (2-space indent, trailing newline), keys in canonical order.
std::string record_json(const ApprovalRecord& record);
// Strict: unknown, duplicate or missing keys and wrong types are refused.
// Throws bws::Error "<file>: ..." (JSON syntax errors carry line and column).
ApprovalRecord parse_record(const std::string& text, const std::string& file);

// "2026-12-17T05:28:21Z"-shaped, with field ranges checked.
bool valid_utc_date(const std::string& date);
// The current UTC time in that form.
std::string utc_now();

}  // namespace bws::approval
