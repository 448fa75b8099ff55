#pragma once
// CSV cell formatting shared by the generated per-message writers (bws/csv.hpp).
// Deterministic by construction: numbers use std::to_chars shortest round-trip
// form (same bits -> same text, and parsing the text gives the bits back);
// no locale, no printf.

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string>

namespace bws {
namespace csv {

// Each call appends one cell, without separator.
void put_double(std::string& out, double v);
void put_float(std::string& out, float v);
void put_int(std::string& out, int64_t v);
void put_bool(std::string& out, int8_t v);  // LCM boolean is int8: "0" or "1"
// RFC 4180: quoted (with "" for ") only when the text holds , " CR or LF.
void put_string(std::string& out, const std::string& s);

// The most characters one cell of each kind can take: shortest round-trip
// doubles are at most 24 ("-2.2250738585072014e-308": sign, 17 digits,
// point, 5-character exponent), floats 15 ("-1.00000075e-36", found by
// formatting all 2^32 floats), int64 20.
inline constexpr std::size_t kMaxDoubleChars = 24, kMaxFloatChars = 15, kMaxIntChars = 20;

// RowWriter: one row appended through a raw cursor. The generated writers
// know a row's numeric width in advance, so the row's space is made once and
// each cell costs one to_chars and nothing else; string appends and their
// capacity checks per cell were a third of a replay's CSV time. Text cells
// grow the row by what they need. The destructor trims the row to what was
// written (the newline is written by end_line()).
class RowWriter {
 public:
  RowWriter(std::string& out, std::size_t max_numeric_bytes) : out_(out) {
    const std::size_t start = out_.size();
    out_.resize(start + max_numeric_bytes);
    p_ = out_.data() + start;
  }
  ~RowWriter() { out_.resize(static_cast<std::size_t>(p_ - out_.data())); }
  RowWriter(const RowWriter&) = delete;
  RowWriter& operator=(const RowWriter&) = delete;

  void num(double v) { number(v, kMaxDoubleChars); }
  void num(float v) { number(v, kMaxFloatChars); }
  void num(int64_t v) { number(v, kMaxIntChars); }
  void boolean(int8_t v) { *p_++ = v != 0 ? '1' : '0'; }
  void comma() { *p_++ = ','; }
  void end_line() { *p_++ = '\n'; }
  void text(const std::string& s);  // RFC 4180 as put_string

 private:
  template <class T>
  void number(T v, std::size_t max_chars) {
    // The reservation covers every cell, so this cannot fail; if it ever
    // did, an empty cell is still valid CSV.
    const auto res = std::to_chars(p_, p_ + max_chars, v);
    if (res.ec == std::errc()) p_ = res.ptr;
  }
  void grow(std::size_t bytes);

  std::string& out_;
  char* p_ = nullptr;
};

}  // namespace csv
}  // namespace bws
