#pragma once
// Strict JSON for the files people write by hand (device configs, subject
// files): a duplicated key is refused (nlohmann would keep the last one
// silently), parse errors name the file, byte, line and column, and values in
// messages are spelt the same way everywhere.

#include <nlohmann/json.hpp>

#include <string>

namespace bws::strict_json {

// Parses `text` (the contents of `file`); throws bws::Error naming the file:
//   "F: duplicate key harness.force_max_n"
//   "F: JSON parse error at byte 17: [json.exception.parse_error.101] parse error at line 2, column 5: ..."
nlohmann::json parse(const std::string& text, const std::string& file);

// Every JSON text a user hands in is first checked for depth: nlohmann
// builds, prints and frees a value recursively, so 100 000 nested brackets
// (200 kB) overflowed the stack, and the duplicate-key guard's key paths made
// deep objects quadratic. Throws "F: JSON nested deeper than 64 levels (at
// byte B)"; parse() calls it, and so do the plain parses of manifests,
// gains and mounting files.
inline constexpr int kMaxDepth = 64;
void require_shallow(const std::string& text, const std::string& file);

// A number as messages print it ("%.10g").
std::string number_text(double v);

// A JSON value with its type for messages, shortened: "string \"abc\"", "array [1,2]".
std::string value_text(const nlohmann::json& v);

}  // namespace bws::strict_json
