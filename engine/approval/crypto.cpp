#include "approval/crypto.hpp"
#include "core/input_file.hpp"

#include "core/error.hpp"

#include <sodium.h>
#include <sys/stat.h>

#include <fstream>
#include <sstream>

namespace bws::approval {
namespace {

void init_sodium() {
  // sodium_init is idempotent and thread-safe; < 0 means the library is unusable.
  if (sodium_init() < 0) throw Error("libsodium could not be initialised");
}

// The single line of a key file, without its line ending.
std::string key_line(const std::filesystem::path& path, const std::string& what) {
  std::string text = read_bytes(path, what);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  if (text.find('\n') != std::string::npos) throw Error(path.string() + ": a " + what + " file is one line of base64");
  return text;
}

void write_file(const std::filesystem::path& path, const std::string& text, mode_t mode) {
  if (std::filesystem::exists(path)) throw Error(path.string() + ": already exists, refusing to overwrite a key");
  // Created with the final mode, so a secret key is never readable by others, not even briefly.
  const mode_t old_mask = ::umask(0077);
  std::ofstream out(path, std::ios::binary);
  ::umask(old_mask);
  if (!out) throw Error(path.string() + ": cannot create key file");
  out << text;
  out.close();
  if (!out) throw Error(path.string() + ": cannot write key file");
  std::filesystem::permissions(path, static_cast<std::filesystem::perms>(mode), std::filesystem::perm_options::replace);
}

}  // namespace

std::string read_bytes(const std::filesystem::path& path, const std::string& what) {
  require_regular_file(path.string(), path.string() + ": " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot read " + what);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(path.string() + ": cannot read " + what);
  return text.str();
}

std::string sha256_file_hex(const std::filesystem::path& path, const std::string& what) {
  return sha256_hex(read_bytes(path, what));
}

std::string base64_encode(const uint8_t* data, size_t size) {
  init_sodium();
  const size_t len = sodium_base64_encoded_len(size, sodium_base64_VARIANT_ORIGINAL);
  std::string out(len, '\0');
  sodium_bin2base64(out.data(), len, data, size, sodium_base64_VARIANT_ORIGINAL);
  out.resize(len - 1);  // drop the terminating NUL sodium writes
  return out;
}

bool base64_decode_exact(const std::string& text, uint8_t* out, size_t size) {
  init_sodium();
  size_t decoded = 0;
  const char* end = nullptr;
  if (sodium_base642bin(out, size, text.data(), text.size(), nullptr, &decoded, &end, sodium_base64_VARIANT_ORIGINAL) != 0)
    return false;
  return decoded == size && end == text.data() + text.size();
}

KeyPair generate_key_pair() {
  init_sodium();
  KeyPair k;
  crypto_sign_keypair(k.public_key.data(), k.secret_key.data());
  return k;
}

bool valid_key_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name)
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) return false;
  return true;
}

void write_key_pair(const std::filesystem::path& dir, const std::string& name, const KeyPair& keys) {
  if (!valid_key_name(name)) throw Error("key name '" + name + "' must match [A-Za-z0-9_-]{1,64}");
  if (!std::filesystem::is_directory(dir)) throw Error(dir.string() + ": not a directory");
  const std::filesystem::path secret = dir / (name + ".key"), pub = dir / (name + ".pub");
  // Both checked before either is written, so a refusal leaves no half pair behind.
  for (const auto& p : {secret, pub})
    if (std::filesystem::exists(p)) throw Error(p.string() + ": already exists, refusing to overwrite a key");
  write_file(secret, base64_encode(keys.secret_key.data(), keys.secret_key.size()) + "\n", 0600);
  write_file(pub, base64_encode(keys.public_key.data(), keys.public_key.size()) + "\n", 0644);
}

PublicKey load_public_key(const std::filesystem::path& path) {
  PublicKey k{};
  if (!base64_decode_exact(key_line(path, "public key"), k.data(), k.size()))
    throw Error(path.string() + ": not a public key (expected base64 of 32 bytes)");
  return k;
}

SecretKey load_secret_key(const std::filesystem::path& path) {
  SecretKey k{};
  if (!base64_decode_exact(key_line(path, "secret key"), k.data(), k.size()))
    throw Error(path.string() + ": not a secret key (expected base64 of 64 bytes)");
  PublicKey from_seed{};
  SecretKey again{};
  crypto_sign_seed_keypair(from_seed.data(), again.data(), k.data());
  if (sodium_memcmp(again.data(), k.data(), k.size()) != 0)
    throw Error(path.string() + ": corrupt secret key (its public half does not match its seed)");
  return k;
}

PublicKey public_key_of(const SecretKey& secret_key) {
  init_sodium();
  PublicKey k{};
  crypto_sign_ed25519_sk_to_pk(k.data(), secret_key.data());
  return k;
}

Signature sign(const std::string& message, const SecretKey& secret_key) {
  init_sodium();
  Signature s{};
  crypto_sign_detached(s.data(), nullptr, reinterpret_cast<const unsigned char*>(message.data()), message.size(),
                       secret_key.data());
  return s;
}

bool signature_valid(const std::string& message, const Signature& signature, const PublicKey& public_key) {
  init_sodium();
  return crypto_sign_verify_detached(signature.data(), reinterpret_cast<const unsigned char*>(message.data()),
                                     message.size(), public_key.data()) == 0;
}

}  // namespace bws::approval
