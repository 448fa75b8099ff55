#pragma once
// The few cryptographic primitives approval needs: SHA-256 of files (over
// core/sha256.hpp), and, over libsodium, base64 (the ORIGINAL alphabet,
// padded) and Ed25519 keys and detached signatures. Key files are one line of base64 (format in
// docs/approval.md); every load error names the file.

#include "core/sha256.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

namespace bws::approval {

using PublicKey = std::array<uint8_t, 32>;  // Ed25519 public key
using SecretKey = std::array<uint8_t, 64>;  // libsodium layout: seed (32) then public key (32)
using Signature = std::array<uint8_t, 64>;  // Ed25519 detached signature

// Throws bws::Error "<path>: cannot read <what>" if the file cannot be read.
std::string sha256_file_hex(const std::filesystem::path& path, const std::string& what = "file");
// The whole file as bytes; throws bws::Error naming the file and `what`.
std::string read_bytes(const std::filesystem::path& path, const std::string& what);

std::string base64_encode(const uint8_t* data, size_t size);
// Exactly `size` bytes of padded ORIGINAL base64 (nothing before or after), or false.
bool base64_decode_exact(const std::string& text, uint8_t* out, size_t size);

struct KeyPair {
  PublicKey public_key{};
  SecretKey secret_key{};
};

KeyPair generate_key_pair();
// Writes DIR/NAME.key (mode 0600) and DIR/NAME.pub. Refuses to overwrite
// either file (a replaced key would orphan every record it signed) and a NAME
// outside [A-Za-z0-9_-]{1,64}.
void write_key_pair(const std::filesystem::path& dir, const std::string& name, const KeyPair& keys);

// Key file loaders: one base64 line (a trailing newline allowed). A secret
// key whose public half does not follow from its seed is refused as corrupt.
PublicKey load_public_key(const std::filesystem::path& path);
SecretKey load_secret_key(const std::filesystem::path& path);
PublicKey public_key_of(const SecretKey& secret_key);

Signature sign(const std::string& message, const SecretKey& secret_key);
bool signature_valid(const std::string& message, const Signature& signature, const PublicKey& public_key);

// Key, signer and module names share this rule so that a name can never be a
// path ("../x") or break the canonical string.
bool valid_key_name(const std::string& name);

}  // namespace bws::approval
