#pragma once
// Text that comes from outside (a script's error or log text, a cell of a
// file, a file name) on its way to a terminal or a page: UTF-8 checking, and
// the control characters that are never text taken out. A protocol script's
// error("\27[2J") used to clear the operator's terminal, and its log text
// reached `bws monitor` the same way.

#include <cstddef>
#include <string>
#include <string_view>

namespace bws {

// Length of the well-formed UTF-8 sequence at in[i], or 0 (RFC 3629: no
// overlong forms, no surrogates, nothing above U+10FFFF).
size_t utf8_sequence_length(std::string_view in, size_t i);

// True when the well-formed sequence at in[i] (of length n) is a control
// character: C0 (U+0000..U+001F, tab, LF and CR included), DEL, or C1
// (U+0080..U+009F, which some terminals obey as escape sequences).
bool is_control_character(std::string_view in, size_t i, size_t n);

// For a terminal: every control character and every byte that is not part of
// well-formed UTF-8 written as an escape (\t, \n, \r, else \xNN, one per
// byte); everything else as it is. keep_layout lets tab and LF through, for
// multi-line output (the console's results).
std::string terminal_safe(std::string_view text, bool keep_layout = false);

// printf into a std::string, its arguments checked against the format by
// the compiler: the one formatter of numbers in messages (several files had
// a private copy of the snprintf-into-a-buffer helper).
std::string formatted(const char* format, ...) __attribute__((format(printf, 1, 2)));

// The UTF-8 byte-order mark that Excel's "CSV UTF-8" and Windows editors put
// before a file's first byte is no part of its text: the readers of text
// files drop it from their first line (a header "\xEF\xBB\xBFtime_s" was a
// missing column 'time_s'; a protocol, a syntax error near '<\239>').
inline constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
inline void drop_utf8_bom(std::string& first_line) {
  if (std::string_view(first_line).substr(0, kUtf8Bom.size()) == kUtf8Bom) first_line.erase(0, kUtf8Bom.size());
}
// A UTF-16 file (Excel's "Unicode Text", a Windows editor's "Unicode") has a
// NUL byte beside every ASCII character; read as bytes, its header was a
// list of missing columns and a protocol "unexpected symbol near '<\255>'".
// Non-empty (the reason, for the reader's error) when the first line starts
// with a UTF-16 byte-order mark or holds a NUL byte.
std::string utf16_refusal(std::string_view first_line);

// text without the characters of `blanks` at either end (a table cell, a
// line of a file).
std::string trim(const std::string& text, const char* blanks = " \t\r");

// Every NUL in text written as the four characters \x00, in place. For text
// that goes on as a C string (an exception's what(), an LCM string field,
// both of which end at the first NUL and lose the rest).
void escape_nul(std::string& text);

// A cell or value quoted in a message: at most max_bytes of it (cut where a
// UTF-8 sequence ends), then "..." and the full length, so that a damaged
// 100 kB cell does not become a 100 kB message.
std::string excerpt(std::string_view text, size_t max_bytes = 40);

}  // namespace bws
