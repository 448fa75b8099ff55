// terminal_safe and excerpt (core/text.hpp): what reaches a terminal from a
// script or a file, byte for byte.
#include "core/text.hpp"
#include "core/error.hpp"

#include <gtest/gtest.h>

#include <string>

namespace bws {
namespace {

TEST(TerminalSafe, ControlCharactersAndBrokenUtf8AreEscapedTextIsKept) {
  EXPECT_EQ(terminal_safe("plain text, 0.5 m/s"), "plain text, 0.5 m/s");
  // UTF-8 text (2, 3 and 4 byte sequences) passes as it is.
  EXPECT_EQ(terminal_safe("Gr\xC3\xB6\xC3\x9F" "e \xE4\xB8\xAD \xF0\x9F\x98\x80"), "Gr\xC3\xB6\xC3\x9F" "e \xE4\xB8\xAD \xF0\x9F\x98\x80");
  // ESC (every terminal escape sequence), BEL, DEL, NUL inside the view.
  EXPECT_EQ(terminal_safe("a\x1b[2Jb\x07" "c\x7f"), "a\\x1b[2Jb\\x07c\\x7f");
  EXPECT_EQ(terminal_safe(std::string("x\0y", 3)), "x\\x00y");
  EXPECT_EQ(terminal_safe("1\t2\n3\r"), "1\\t2\\n3\\r");
  // C1 controls (U+0080..U+009F; 0x9B is CSI to some terminals), and the first
  // character after them, U+00A0, which is text.
  EXPECT_EQ(terminal_safe("\xC2\x9B" "1m\xC2\xA0"), "\\xc2\\x9b1m\xC2\xA0");
  // Not UTF-8: a lone continuation byte, a truncated sequence, an overlong
  // form, a surrogate, 0xFF.
  EXPECT_EQ(terminal_safe("\x80"), "\\x80");
  EXPECT_EQ(terminal_safe("\xE4\xB8"), "\\xe4\\xb8");
  EXPECT_EQ(terminal_safe("\xC0\xAF"), "\\xc0\\xaf");
  EXPECT_EQ(terminal_safe("\xED\xA0\x80"), "\\xed\\xa0\\x80");
  EXPECT_EQ(terminal_safe("\xFF"), "\\xff");
  // The console's multi-line results keep their lines and tabs, nothing else.
  EXPECT_EQ(terminal_safe("1\t2\n3\x1b[0m\r", true), "1\t2\n3\\x1b[0m\\r");
}

TEST(Excerpt, LongTextIsCutOnACharacterBoundaryWithItsLength) {
  EXPECT_EQ(excerpt("short"), "short");
  EXPECT_EQ(excerpt(std::string(40, '9')), std::string(40, '9'));
  EXPECT_EQ(excerpt(std::string(400, '9')), std::string(40, '9') + "... (400 bytes)");
  // 20 two-byte characters fit in 40 bytes; a 41st byte would split one.
  std::string umlauts;
  for (int i = 0; i < 30; ++i) umlauts += "\xC3\xB6";
  EXPECT_EQ(excerpt(umlauts, 41), umlauts.substr(0, 40) + "... (60 bytes)");
  EXPECT_EQ(excerpt(std::string(50, '\xFF'), 10), std::string(10, '\xFF') + "... (50 bytes)");
}

TEST(EscapeNul, EveryNulBecomesFourCharacters) {
  std::string s("a\0b\0\0", 5);
  escape_nul(s);
  EXPECT_EQ(s, "a\\x00b\\x00\\x00");
  std::string none = "plain";
  escape_nul(none);
  EXPECT_EQ(none, "plain");
}

TEST(Error, AMessageWithANulKeepsTheTextAfterIt) {
  // what() is read as a C string: the NUL is kept as \x00, not an early end.
  const Error e(std::string("file.csv:3: cell 'a\0b'", 22));
  EXPECT_STREQ(e.what(), "file.csv:3: cell 'a\\x00b'");
}

}  // namespace
}  // namespace bws
