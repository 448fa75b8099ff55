#include "approval/approval.hpp"

#include "approval/crypto.hpp"
#include "approval/lua_requires.hpp"
#include "core/error.hpp"

#include <fstream>
#include <set>

namespace bws::approval {
namespace {

// '/'-separated path relative to the root, or "" if `p` lies outside it.
std::string inside_root(const fs::path& root, const fs::path& p) {
  const fs::path rel = fs::weakly_canonical(p).lexically_relative(fs::weakly_canonical(root));
  if (rel.empty() || *rel.begin() == "..") return "";
  return rel.generic_string();
}

std::string relative_protocol(const fs::path& root, const fs::path& protocol) {
  const std::string rel = inside_root(root, protocol);
  if (rel.empty()) throw Error(protocol.string() + ": protocol is not inside the repository root " + root.string());
  return rel;
}

// A pinned file is named relative to the root when it lies inside it, so the
// record survives moving the checkout; otherwise by its absolute path.
PinnedFile pin(const fs::path& root, const fs::path& file, const std::string& what) {
  if (!fs::is_regular_file(file)) throw Error(file.string() + ": cannot read " + what);
  std::string path = inside_root(root, file);
  if (path.empty()) path = fs::weakly_canonical(file).generic_string();
  return {path, sha256_file_hex(file, what)};
}

fs::path resolve(const fs::path& root, const std::string& path) {
  const fs::path p(path);
  return p.is_absolute() ? p : root / p;
}

fs::path public_key_path(const fs::path& root, const std::string& signer) {
  return root / "protocols" / "keys" / (signer + ".pub");
}

void write_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw Error(tmp.string() + ": cannot write approval record");
  }
  // rename() is atomic: a reader sees the old record or the new one, never half.
  fs::rename(tmp, path);
}

VerifyResult result(VerifyStatus status, std::string message) {
  VerifyResult r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

std::string changed(const std::string& what, const std::string& actual, const std::string& approved) {
  return what + " changed since approval: sha256 " + actual + ", approved " + approved;
}

// "" if the file on disk still has the pinned hash, else why not.
std::string pinned_mismatch(const fs::path& root, const PinnedFile& pinned, const std::string& what) {
  // approve() names a file inside the root relative to it and any other by
  // its absolute path; a relative path that climbs out is neither.
  const fs::path lexical = fs::path(pinned.path).lexically_normal();
  if (!lexical.is_absolute() && !lexical.empty() && *lexical.begin() == "..")
    return what + " is pinned at " + pinned.path + ", which leaves the repository (a file outside it is pinned by its "
           "absolute path)";
  const fs::path file = resolve(root, pinned.path);
  if (!fs::is_regular_file(file)) return what + " " + pinned.path + " is missing (approved sha256 " + pinned.sha256 + ")";
  const std::string actual = sha256_file_hex(file, what);
  return actual == pinned.sha256 ? "" : changed(what + " " + pinned.path, actual, pinned.sha256);
}

}  // namespace

const char* status_name(VerifyStatus status) {
  switch (status) {
    case VerifyStatus::Verified: return "verified";
    case VerifyStatus::NoRecord: return "no record";
    case VerifyStatus::HashMismatch: return "hash mismatch";
    case VerifyStatus::BadSignature: return "bad signature";
  }
  return "?";
}

fs::path find_repo_root(const fs::path& protocol) {
  const fs::path start = fs::weakly_canonical(fs::absolute(protocol)).parent_path();
  for (fs::path dir = start;; dir = dir.parent_path()) {
    if (fs::is_directory(dir / "protocols") && fs::is_directory(dir / "scripts")) return dir;
    if (dir == dir.root_path() || dir.empty()) break;
  }
  throw Error(protocol.string() + ": no repository root (a folder holding protocols/ and scripts/) above this file");
}

fs::path record_path(const fs::path& repo_root, const fs::path& protocol) {
  return repo_root / "protocols" / "approvals" / (protocol.stem().string() + ".json");
}

ApprovalRecord approve(const fs::path& root, const fs::path& protocol, const ApproveOptions& o) {
  ApprovalRecord r;
  r.protocol.path = relative_protocol(root, protocol);
  r.protocol.sha256 = sha256_file_hex(protocol, "protocol");
  for (const RequiredModule& m : required_modules(root, r.protocol.path))
    r.modules.push_back({m.name, m.path, sha256_file_hex(root / m.path, "module")});
  if (!o.model.empty()) r.model = pin(root, o.model, "model");
  if (!o.device_config.empty()) r.device_config = pin(root, o.device_config, "device config");
  r.signer = o.signer;
  r.date_utc = o.date_utc;
  const std::string message = canonical_string(r);  // also checks every field

  // A record signed with a key whose public half is not published under the
  // signer's name could never verify; refuse it now rather than in the clinic.
  const SecretKey secret = load_secret_key(o.secret_key);
  const fs::path pub_path = public_key_path(root, r.signer);
  if (!fs::is_regular_file(pub_path))
    throw Error("signer '" + r.signer + "' has no public key " + pub_path.string() + " (public keys are trusted only from protocols/keys/)");
  if (load_public_key(pub_path) != public_key_of(secret))
    throw Error(o.secret_key.string() + ": this secret key does not belong to " + pub_path.string());
  const Signature sig = sign(message, secret);
  r.signature = base64_encode(sig.data(), sig.size());

  const fs::path out = record_path(root, protocol);
  fs::create_directories(out.parent_path());
  write_atomically(out, record_json(r));
  return r;
}

VerifyResult verify(const fs::path& root, const fs::path& protocol) {
  const std::string rel = relative_protocol(root, protocol);
  const fs::path record_file = record_path(root, protocol);
  // Named as it lies under the root, not as what it links to (a record that
  // is a symbolic link out of the root would otherwise be named "").
  const std::string record_name = record_file.lexically_relative(root).generic_string();
  if (!fs::exists(record_file)) return result(VerifyStatus::NoRecord, rel + ": no approval record (" + record_name + ")");

  // 1. The record is authentic: well formed, signed by a key in protocols/keys/.
  ApprovalRecord r;
  try {
    r = parse_record(read_bytes(record_file, "approval record"), record_name);
  } catch (const Error& e) {
    return result(VerifyStatus::BadSignature, e.what());
  }
  const fs::path pub_path = public_key_path(root, r.signer);
  const std::string pub_name = "protocols/keys/" + r.signer + ".pub";
  if (!fs::is_regular_file(pub_path))
    return result(VerifyStatus::BadSignature,
                  record_name + ": signer '" + r.signer + "' has no public key in protocols/keys/ (" + pub_name + ")");
  PublicKey pub{};
  Signature sig{};
  try {
    pub = load_public_key(pub_path);
  } catch (const Error& e) {
    return result(VerifyStatus::BadSignature, e.what());
  }
  if (!base64_decode_exact(r.signature, sig.data(), sig.size()))
    return result(VerifyStatus::BadSignature, record_name + ": signature is not base64 of 64 bytes");
  if (!signature_valid(canonical_string(r), sig, pub))
    return result(VerifyStatus::BadSignature, record_name + ": signature does not verify with " + pub_name);
  if (r.protocol.path != rel)
    return result(VerifyStatus::NoRecord, rel + ": no approval record (" + record_name + " approves " + r.protocol.path + ")");

  // 2. Every module the sources require now is in the record. Checked before
  // the hashes because "requires 'extra', which the record does not list"
  // says more than "the protocol changed". A scan that fails (a new
  // non-literal require, a missing module file) implies changed bytes, so it
  // is reported after the hash that says which file changed.
  std::set<std::string> listed;
  for (const ModuleEntry& m : r.modules) listed.insert(m.name);
  std::string scan_error;
  try {
    for (const RequiredModule& m : required_modules(root, rel))
      if (!listed.count(m.name))
        return result(VerifyStatus::HashMismatch, rel + ": requires module '" + m.name + "' (" + m.path +
                                                      "), which the approval record does not list");
  } catch (const Error& e) {
    scan_error = e.what();
  }

  // 3. The bytes on disk are the approved bytes.
  const std::string actual = sha256_file_hex(protocol, "protocol");
  if (actual != r.protocol.sha256) return result(VerifyStatus::HashMismatch, changed("protocol " + rel, actual, r.protocol.sha256));
  for (const ModuleEntry& m : r.modules) {
    // `require 'name'` loads module_path(name); a record pinning a module at
    // another file pins nothing the session runs.
    std::string want;
    try {
      want = module_path(m.name);
    } catch (const Error& e) {
      return result(VerifyStatus::HashMismatch, record_name + ": " + e.what());
    }
    if (m.path != want)
      return result(VerifyStatus::HashMismatch, record_name + ": module '" + m.name + "' is pinned at " + m.path +
                                                    ", but require '" + m.name + "' loads " + want);
    const std::string why = pinned_mismatch(root, {m.path, m.sha256}, "module " + m.name);
    if (!why.empty()) return result(VerifyStatus::HashMismatch, rel + ": " + why);
  }
  // With every hash equal this can only fail if the scan rules themselves changed.
  if (!scan_error.empty()) return result(VerifyStatus::HashMismatch, scan_error);
  if (r.model) {
    const std::string why = pinned_mismatch(root, *r.model, "model");
    if (!why.empty()) return result(VerifyStatus::HashMismatch, rel + ": " + why);
  }
  if (r.device_config) {
    const std::string why = pinned_mismatch(root, *r.device_config, "device config");
    if (!why.empty()) return result(VerifyStatus::HashMismatch, rel + ": " + why);
  }
  VerifyResult ok = result(VerifyStatus::Verified, rel + ": approved by " + r.signer + " on " + r.date_utc + " (" +
                                                       std::to_string(r.modules.size()) + " module" +
                                                       (r.modules.size() == 1 ? "" : "s") + ")");
  ok.record = std::move(r);
  return ok;
}

ClinicCheck check_for_clinic(const fs::path& root, const fs::path& protocol, const fs::path& model,
                             const fs::path& device_config) {
  ClinicCheck c;
  const VerifyResult v = verify(root, protocol);
  c.status = v.status;
  c.message = v.message;
  if (v.status != VerifyStatus::Verified) return c;
  const auto refuse_unpinned = [&](const std::optional<PinnedFile>& pinned, const fs::path& given, const std::string& what) {
    if (!pinned) return false;
    if (given.empty()) {
      c.message = v.record.protocol.path + ": the approval pins " + what + " " + pinned->path + " (sha256 " +
                  pinned->sha256 + "), but the run names none";
      return true;
    }
    const std::string actual = sha256_file_hex(given, what);
    if (actual == pinned->sha256) return false;
    c.message = v.record.protocol.path + ": " + what + " " + given.string() + " has sha256 " + actual +
                ", the approval pins sha256 " + pinned->sha256 + " (" + pinned->path + ")";
    return true;
  };
  if (refuse_unpinned(v.record.model, model, "model") ||
      refuse_unpinned(v.record.device_config, device_config, "device config")) {
    c.status = VerifyStatus::HashMismatch;
    return c;
  }
  c.allowed = true;
  for (const ModuleEntry& m : v.record.modules) c.modules[m.name] = m.sha256;
  return c;
}

std::map<std::string, std::string> approved_modules(const fs::path& root, const fs::path& protocol) {
  const VerifyResult v = verify(root, protocol);
  if (v.status != VerifyStatus::Verified) throw Error(v.message);
  std::map<std::string, std::string> modules;
  for (const ModuleEntry& m : v.record.modules) modules[m.name] = m.sha256;
  return modules;
}

void check_module_bytes(const std::map<std::string, std::string>& approved, const std::string& name,
                        const std::string& bytes) {
  const auto it = approved.find(name);
  if (it == approved.end()) throw Error("require \"" + name + "\": module is not in the approval record");
  const std::string actual = sha256_hex(bytes);
  if (actual != it->second)
    throw Error("require \"" + name + "\": module changed since approval: sha256 " + actual + ", approved " + it->second);
}

}  // namespace bws::approval
