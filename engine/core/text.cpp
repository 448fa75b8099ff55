#include "core/text.hpp"

#include <cstdarg>
#include <cstdio>

#include <cstdio>

namespace bws {

size_t utf8_sequence_length(std::string_view in, size_t i) {
  const auto b = [&](size_t k) { return i + k < in.size() ? static_cast<unsigned char>(in[i + k]) : 0u; };
  const auto cont = [&](size_t k) { return (b(k) & 0xC0u) == 0x80u; };
  const unsigned c = b(0);
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF) return cont(1) ? 2 : 0;
  if (c >= 0xE0 && c <= 0xEF) {
    const unsigned lo = c == 0xE0 ? 0xA0 : 0x80, hi = c == 0xED ? 0x9F : 0xBF;
    return b(1) >= lo && b(1) <= hi && cont(2) ? 3 : 0;
  }
  if (c >= 0xF0 && c <= 0xF4) {
    const unsigned lo = c == 0xF0 ? 0x90 : 0x80, hi = c == 0xF4 ? 0x8F : 0xBF;
    return b(1) >= lo && b(1) <= hi && cont(2) && cont(3) ? 4 : 0;
  }
  return 0;
}

bool is_control_character(std::string_view in, size_t i, size_t n) {
  const auto u = static_cast<unsigned char>(in[i]);
  if (n == 1) return u < 0x20 || u == 0x7F;
  return n == 2 && u == 0xC2 && static_cast<unsigned char>(in[i + 1]) < 0xA0;
}

std::string terminal_safe(std::string_view text, bool keep_layout) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    const size_t n = utf8_sequence_length(text, i);
    const bool layout = keep_layout && (text[i] == '\t' || text[i] == '\n');
    if (n != 0 && (layout || !is_control_character(text, i, n))) {
      out.append(text.data() + i, n);
      i += n;
      continue;
    }
    const size_t bytes = n == 0 ? 1 : n;
    for (size_t k = 0; k < bytes; ++k) {
      const char c = text[i + k];
      if (c == '\t') out += "\\t";
      else if (c == '\n') out += "\\n";
      else if (c == '\r') out += "\\r";
      else {
        char hex[5];
        std::snprintf(hex, sizeof hex, "\\x%02x", static_cast<unsigned char>(c));
        out += hex;
      }
    }
    i += bytes;
  }
  return out;
}

std::string excerpt(std::string_view text, size_t max_bytes) {
  if (text.size() <= max_bytes) return std::string(text);
  size_t end = 0;
  for (size_t n; end < text.size() && (n = utf8_sequence_length(text, end)) != 0 && end + n <= max_bytes;) end += n;
  if (end == 0) end = max_bytes;  // not UTF-8 at the start: cut by bytes
  return std::string(text.substr(0, end)) + "... (" + std::to_string(text.size()) + " bytes)";
}

std::string utf16_refusal(std::string_view first_line) {
  const std::string_view head = first_line.substr(0, 2);
  const char* const save = ": save it as UTF-8 text";
  if (head == "\xFF\xFE" || head == "\xFE\xFF")
    return std::string("is UTF-16 text (it begins with the byte-order mark ") + (head[0] == '\xFF' ? "FF FE" : "FE FF") +
           ")" + save;
  if (first_line.find('\0') != std::string_view::npos) return std::string("has NUL bytes in its first line (UTF-16 text?)") + save;
  return "";
}

std::string trim(const std::string& text, const char* blanks) {
  const size_t a = text.find_first_not_of(blanks);
  if (a == std::string::npos) return {};
  return text.substr(a, text.find_last_not_of(blanks) - a + 1);
}

void escape_nul(std::string& text) {
  for (size_t at = text.find('\0'); at != std::string::npos; at = text.find('\0', at + 4)) text.replace(at, 1, "\\x00");
}

std::string formatted(const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list again;
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  std::string out(n > 0 ? static_cast<size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(out.data(), out.size() + 1, format, again);
  va_end(again);
  return out;
}

}  // namespace bws
