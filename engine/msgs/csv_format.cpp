#include "msgs/csv_format.hpp"

#include <charconv>
#include <system_error>

namespace bws {
namespace csv {

namespace {
template <class T>
void put_number(std::string& out, T v) {
  char buf[32];  // shortest double is at most 24 chars ("-1.2345678901234567e-308")
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  // Cannot fail with 32 bytes; if it ever did, an empty cell is still valid CSV.
  // append(pointer, count), not append(first, last): the iterator form goes
  // through the general replace path, a measurable share of a replay's CSV time.
  if (res.ec == std::errc()) out.append(buf, static_cast<size_t>(res.ptr - buf));
}
}  // namespace

void put_double(std::string& out, double v) { put_number(out, v); }
void put_float(std::string& out, float v) { put_number(out, v); }
void put_int(std::string& out, int64_t v) { put_number(out, v); }
void put_bool(std::string& out, int8_t v) { out += v != 0 ? '1' : '0'; }

void put_string(std::string& out, const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) {
    out += s;
    return;
  }
  out += '"';
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

}  // namespace csv
}  // namespace bws
