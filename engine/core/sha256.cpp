#include "core/sha256.hpp"
#include "core/input_file.hpp"

#include "core/error.hpp"

#include <openssl/evp.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

namespace bws {
namespace {

struct ContextDeleter {
  void operator()(EVP_MD_CTX* c) const { EVP_MD_CTX_free(c); }
};
using Context = std::unique_ptr<EVP_MD_CTX, ContextDeleter>;

Context new_context() {
  Context c(EVP_MD_CTX_new());
  if (!c || EVP_DigestInit_ex(c.get(), EVP_sha256(), nullptr) != 1) throw Error("SHA-256: OpenSSL could not start a digest");
  return c;
}

void update(EVP_MD_CTX* c, const void* data, size_t size) {
  if (EVP_DigestUpdate(c, data, size) != 1) throw Error("SHA-256: OpenSSL digest update failed");
}

Sha256Digest finish(EVP_MD_CTX* c) {
  Sha256Digest d{};
  unsigned int n = 0;
  if (EVP_DigestFinal_ex(c, d.data(), &n) != 1 || n != d.size()) throw Error("SHA-256: OpenSSL digest failed");
  return d;
}

}  // namespace

Sha256Digest sha256(const void* data, size_t size) {
  const Context c = new_context();
  update(c.get(), data, size);
  return finish(c.get());
}

std::string to_hex(const uint8_t* data, size_t size) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s(2 * size, '0');
  for (size_t i = 0; i < size; ++i) {
    s[2 * i] = kDigits[data[i] >> 4];
    s[2 * i + 1] = kDigits[data[i] & 15];
  }
  return s;
}

std::string sha256_hex(std::string_view bytes) {
  const Sha256Digest d = sha256(bytes.data(), bytes.size());
  return to_hex(d.data(), d.size());
}

std::string file_sha256_hex(const std::string& path) {
  require_regular_file(path, "file " + path);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error("file " + path + ": cannot open (" + std::strerror(errno) + ")");
  const Context c = new_context();
  std::vector<unsigned char> block(1 << 20);
  size_t n = 0;
  try {
    while ((n = std::fread(block.data(), 1, block.size(), f)) > 0) update(c.get(), block.data(), n);
  } catch (...) {
    std::fclose(f);
    throw;
  }
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw Error("file " + path + ": read error");
  const Sha256Digest d = finish(c.get());
  return to_hex(d.data(), d.size());
}

}  // namespace bws
