#pragma once
// CSV cell formatting shared by the generated per-message writers (bws/csv.hpp).
// Deterministic by construction: numbers use std::to_chars shortest round-trip
// form (same bits -> same text, and parsing the text gives the bits back);
// no locale, no printf. Each call appends one cell, without separator.

#include <cstdint>
#include <string>

namespace bws {
namespace csv {

void put_double(std::string& out, double v);
void put_float(std::string& out, float v);
void put_int(std::string& out, int64_t v);
void put_bool(std::string& out, int8_t v);  // LCM boolean is int8: "0" or "1"
// RFC 4180: quoted (with "" for ") only when the text holds , " CR or LF.
void put_string(std::string& out, const std::string& s);

}  // namespace csv
}  // namespace bws
