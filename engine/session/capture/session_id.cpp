#include "session/capture/session_id.hpp"

#include <cstdio>

#include "core/error.hpp"

namespace bws {
namespace capture {

namespace {
std::tm to_utc(std::time_t t) {
  std::tm tm{};
  if (gmtime_r(&t, &tm) == nullptr) {
    throw Error("session time " + std::to_string(static_cast<long long>(t)) +
                " cannot be expressed as a UTC date");
  }
  return tm;
}

std::string format(std::time_t t, const char* fmt) {
  const std::tm tm = to_utc(t);
  char buf[64];
  const size_t n = std::strftime(buf, sizeof buf, fmt, &tm);
  BWS_DEMAND(n > 0);
  return std::string(buf, n);
}
}  // namespace

std::string utc_compact(std::time_t t) { return format(t, "%Y%m%dT%H%M%SZ"); }
std::string utc_iso8601(std::time_t t) { return format(t, "%Y-%m-%dT%H:%M:%SZ"); }

std::string make_session_id(const std::string& kind, std::time_t start_utc, uint64_t seed) {
  bool ok = !kind.empty() && kind.front() != '-' && kind.back() != '-';
  for (size_t i = 0; ok && i < kind.size(); ++i) {
    const char c = kind[i];
    ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || (c == '-' && kind[i - 1] != '-');
  }
  if (!ok) {
    throw Error("session kind '" + kind +
                "' is not usable in a folder name (want lowercase words like 'sim' or 'live-run')");
  }
  return kind + "-" + utc_compact(start_utc) + "-seed" + std::to_string(seed);
}

}  // namespace capture
}  // namespace bws
