#pragma once
// Session identifiers and UTC time text for session folders and manifests.
// The wall clock is never read here: callers pass the time in, so a test (or a
// replay) that injects the same time gets the same folder name.

#include <cstdint>
#include <ctime>
#include <string>

namespace bws {
namespace capture {

// "20240131T120000Z" (ISO 8601 basic format, UTC), for folder names.
std::string utc_compact(std::time_t t);
// "2024-01-31T12:00:00Z" (ISO 8601 extended format, UTC), for the manifest.
std::string utc_iso8601(std::time_t t);

// "<kind>-<yyyymmddThhmmssZ>-seed<N>", e.g. "sim-20240131T120000Z-seed7".
// kind must be non-empty [a-z0-9] words joined by '-' (it names a folder);
// anything else throws bws::Error naming the value.
std::string make_session_id(const std::string& kind, std::time_t start_utc, uint64_t seed);

}  // namespace capture
}  // namespace bws
