// A small Lua tokenizer: just enough of the lexical grammar (comments, the
// three string forms, identifiers, punctuation) to find `require` calls
// without being fooled by text inside strings or comments.
#include "approval/lua_requires.hpp"

#include "approval/crypto.hpp"
#include "core/error.hpp"

#include <cctype>
#include <cstring>
#include <map>
#include <set>

namespace bws::approval {
namespace {

enum class Tok { End, Name, String, Punct, Other };

struct Token {
  Tok kind = Tok::End;
  std::string text;  // name, string contents, or the punctuation character
  long line = 1;
};

class Lexer {
 public:
  Lexer(const std::string& src, const std::string& file) : s_(src), file_(file) {}

  Token next() {
    skip_space_and_comments();
    Token t;
    t.line = line_;
    if (i_ >= s_.size()) return t;
    const char c = s_[i_];
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const size_t start = i_;
      while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_')) ++i_;
      t.kind = Tok::Name;
      t.text = s_.substr(start, i_ - start);
    } else if (std::isdigit(static_cast<unsigned char>(c))) {
      // Numbers (incl. 0x1p4, 1e-3) are skipped whole so "1e" never reads as a name.
      while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '.' ||
                                ((s_[i_] == '-' || s_[i_] == '+') && s_[i_ - 1] != 0 && std::strchr("eEpP", s_[i_ - 1]))))
        ++i_;
      t.kind = Tok::Other;
    } else if (c == '"' || c == '\'') {
      t.kind = Tok::String;
      t.text = quoted(c);
    } else if (c == '[' && long_bracket_level() >= 0) {
      t.kind = Tok::String;
      t.text = long_bracket("string");
    } else {
      ++i_;
      t.kind = Tok::Punct;
      t.text = std::string(1, c);
    }
    return t;
  }

 private:
  [[noreturn]] void fail(long line, const std::string& what) const { throw Error(where(file_, line, what)); }

  void skip_space_and_comments() {
    while (i_ < s_.size()) {
      const char c = s_[i_];
      if (c == '\n') {
        ++line_;
        ++i_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++i_;
      } else if (c == '-' && i_ + 1 < s_.size() && s_[i_ + 1] == '-') {
        i_ += 2;
        if (i_ < s_.size() && s_[i_] == '[' && long_bracket_level() >= 0) {
          long_bracket("comment");
        } else {
          while (i_ < s_.size() && s_[i_] != '\n') ++i_;
        }
      } else {
        return;
      }
    }
  }

  // At '[': the level of a long bracket "[==[" opening here, or -1.
  int long_bracket_level() const {
    size_t j = i_ + 1;
    while (j < s_.size() && s_[j] == '=') ++j;
    return j < s_.size() && s_[j] == '[' ? static_cast<int>(j - i_ - 1) : -1;
  }

  std::string long_bracket(const char* what) {
    const long start_line = line_;
    const int level = long_bracket_level();
    i_ += static_cast<size_t>(level) + 2;
    const std::string close = "]" + std::string(static_cast<size_t>(level), '=') + "]";
    const size_t end = s_.find(close, i_);
    if (end == std::string::npos) fail(start_line, std::string("unfinished long ") + what);
    std::string body = s_.substr(i_, end - i_);
    for (char ch : body) line_ += ch == '\n';
    // Lua drops a newline that directly follows the opening bracket.
    if (!body.empty() && body[0] == '\n') body.erase(0, 1);
    i_ = end + close.size();
    return body;
  }

  // Raw contents between quotes: escapes are kept as written, which is enough
  // here because a module name containing '\' is refused anyway.
  std::string quoted(char q) {
    const long start_line = line_;
    std::string body;
    for (++i_; i_ < s_.size(); ++i_) {
      const char ch = s_[i_];
      if (ch == q) {
        ++i_;
        return body;
      }
      if (ch == '\n') fail(start_line, "unfinished string");
      if (ch == '\\' && i_ + 1 < s_.size()) {
        body += ch;
        if (s_[i_ + 1] == '\n') ++line_;  // an escaped newline continues the string
        body += s_[++i_];
        continue;
      }
      body += ch;
    }
    fail(start_line, "unfinished string");
  }

  const std::string& s_;
  const std::string& file_;
  size_t i_ = 0;
  long line_ = 1;
};

}  // namespace

bool valid_module_name(const std::string& name) {
  if (name.empty() || name.size() > 128) return false;
  bool segment_start = true;
  for (char c : name) {
    if (c == '.') {
      if (segment_start) return false;
      segment_start = true;
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '_') {
      segment_start = false;
    } else {
      return false;
    }
  }
  return !segment_start;
}

std::string module_path(const std::string& name) {
  if (!valid_module_name(name)) throw Error("module name '" + name + "' must be dotted identifiers ([A-Za-z0-9_]+ joined by '.')");
  std::string p = "scripts/lib/";
  for (char c : name) p += c == '.' ? '/' : c;
  return p + ".lua";
}

std::vector<RequireCall> scan_requires(const std::string& source, const std::string& file) {
  Lexer lex(source, file);
  std::vector<RequireCall> calls;
  Token prev;  // kind End at the start
  Token t = lex.next();
  while (t.kind != Tok::End) {
    const bool field = prev.kind == Tok::Punct && (prev.text == "." || prev.text == ":");
    if (t.kind == Tok::Name && t.text == "require" && !field) {
      const long line = t.line;
      Token arg = lex.next();
      bool ok = false;
      if (arg.kind == Tok::String) {
        ok = true;
      } else if (arg.kind == Tok::Punct && arg.text == "(") {
        arg = lex.next();
        const Token close = arg.kind == Tok::String ? lex.next() : Token{};
        ok = arg.kind == Tok::String && close.kind == Tok::Punct && close.text == ")";
      }
      if (!ok)
        throw Error(where(file, line, "require needs a string literal module name (require \"name\") so the approval can pin it"));
      if (!valid_module_name(arg.text))
        throw Error(where(file, line, "require \"" + arg.text + "\": module name must be dotted identifiers ([A-Za-z0-9_]+ joined by '.')"));
      calls.push_back({arg.text, line});
      prev = arg;
      t = lex.next();
      continue;
    }
    prev = t;
    t = lex.next();
  }
  return calls;
}

std::vector<RequiredModule> required_modules(const std::filesystem::path& repo_root, const std::string& protocol) {
  std::map<std::string, std::string> found;  // name -> path, sorted by name
  std::vector<std::string> pending = {protocol};
  std::set<std::string> scanned;
  while (!pending.empty()) {
    const std::string file = pending.back();
    pending.pop_back();
    if (!scanned.insert(file).second) continue;
    const std::string source = read_bytes(repo_root / file, "Lua source");
    for (const RequireCall& call : scan_requires(source, file)) {
      const std::string path = module_path(call.module);
      if (!std::filesystem::is_regular_file(repo_root / path))
        throw Error(where(file, call.line, "require \"" + call.module + "\": no module file " + path));
      if (found.emplace(call.module, path).second) pending.push_back(path);
    }
  }
  std::vector<RequiredModule> out;
  for (const auto& [name, path] : found) out.push_back({name, path});
  return out;
}

}  // namespace bws::approval
