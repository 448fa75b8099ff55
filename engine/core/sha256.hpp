#pragma once
// SHA-256, the one hash of the project: model and dataset checksums, session
// manifests (protocol, model, device config, a replayed log), approval records.
// It comes from OpenSSL's libcrypto, which uses the CPU's SHA extensions where
// they exist: on this project's machines 2.5x libsodium's portable code, which
// matters for the hundreds of MB of a session log (a 30-minute log is 300 MB).
// libsodium still does the signatures (engine/approval).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace bws {

using Sha256Digest = std::array<uint8_t, 32>;

Sha256Digest sha256(const void* data, size_t size);
std::string sha256_hex(std::string_view bytes);  // lower-case hex
// Streamed in 1 MiB blocks. Throws bws::Error "file PATH: cannot open (reason)" / "file PATH: read error".
std::string file_sha256_hex(const std::string& path);
std::string to_hex(const uint8_t* data, size_t size);  // lower-case

}  // namespace bws
