#include "core/strict_json.hpp"

#include "core/error.hpp"

#include <cstdio>
#include <set>
#include <vector>

namespace bws::strict_json {
namespace {

using nlohmann::json;

// nlohmann keeps the last of two equal keys; a duplicated key is as ambiguous
// as a misspelt one, so the parse callback refuses it, naming its full path.
class DuplicateKeyGuard {
 public:
  explicit DuplicateKeyGuard(const std::string& file) : file_(file) {}
  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        keys_.emplace_back();
        path_.resize(keys_.size() - 1);
        break;
      case json::parse_event_t::object_end:
        keys_.pop_back();
        break;
      case json::parse_event_t::key: {
        const std::string key = parsed.get<std::string>();
        path_.resize(keys_.size() - 1);
        std::string full;
        for (const auto& p : path_) full += p + ".";
        full += key;
        if (!keys_.back().insert(key).second) throw Error(file_ + ": duplicate key " + full);
        path_.push_back(key);
        break;
      }
      default:
        break;
    }
    return true;
  }

 private:
  std::string file_;
  std::vector<std::set<std::string>> keys_;  // keys seen, per open object
  std::vector<std::string> path_;            // key of each open object
};

}  // namespace

void require_shallow(const std::string& text, const std::string& file) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxDepth)
        throw Error(file + ": JSON nested deeper than " + std::to_string(kMaxDepth) + " levels (at byte " +
                    std::to_string(i) + ")");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

json parse(const std::string& text, const std::string& file) {
  require_shallow(text, file);
  try {
    return json::parse(text, DuplicateKeyGuard(file));
  } catch (const json::parse_error& e) {
    // e.what() carries nlohmann's "line L, column C"; the byte offset is added for tools.
    throw Error(file + ": JSON parse error at byte " + std::to_string(e.byte) + ": " + e.what());
  } catch (const json::exception& e) {  // e.g. a number that overflows a double
    throw Error(file + ": JSON error: " + e.what());
  }
}

std::string number_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string value_text(const json& v) {
  std::string s = v.dump();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return std::string(v.type_name()) + " " + s;
}

}  // namespace bws::strict_json
