#include "msgs/csv_format.hpp"

#include <algorithm>
#include <charconv>
#include <system_error>

namespace bws {
namespace csv {

// The single-cell forms are rows of one cell.
void put_double(std::string& out, double v) { RowWriter(out, kMaxDoubleChars).num(v); }
void put_float(std::string& out, float v) { RowWriter(out, kMaxFloatChars).num(v); }
void put_int(std::string& out, int64_t v) { RowWriter(out, kMaxIntChars).num(v); }
void put_bool(std::string& out, int8_t v) { RowWriter(out, 1).boolean(v); }
void put_string(std::string& out, const std::string& s) { RowWriter(out, 0).text(s); }

void RowWriter::grow(std::size_t bytes) {
  // Added at the end, so the numeric reservation still lies ahead of the cursor.
  const std::size_t at = static_cast<std::size_t>(p_ - out_.data());
  out_.resize(out_.size() + bytes);
  p_ = out_.data() + at;
}

void RowWriter::text(const std::string& s) {
  grow(2 * s.size() + 2);  // every char doubled (all quotes) plus the two quotes
  if (s.find_first_of(",\"\r\n") == std::string::npos) {
    p_ = std::copy(s.begin(), s.end(), p_);
    return;
  }
  *p_++ = '"';
  for (char c : s) {
    if (c == '"') *p_++ = '"';
    *p_++ = c;
  }
  *p_++ = '"';
}

}  // namespace csv
}  // namespace bws
