#include "session/console/wire.hpp"

namespace bws::console {

std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '\\') out += "\\\\";
    else if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else out += c;
  }
  return out;
}

std::string unescape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c != '\\' || i + 1 == text.size()) {
      out += c;
      continue;
    }
    const char n = text[++i];
    out += n == 'n' ? '\n' : n == 'r' ? '\r' : n;  // "\\\\" -> "\\"; an unknown escape keeps its character
  }
  return out;
}

void split_verb(const std::string& line, std::string* verb, std::string* rest) {
  const size_t sp = line.find(' ');
  *verb = line.substr(0, sp);
  *rest = sp == std::string::npos ? std::string() : line.substr(sp + 1);
}

}  // namespace bws::console
