#pragma once
// Errors. Argument and input checks throw bws::Error with a message that names
// the bad value (and file/line where there is one). BWS_DEMAND is an always-on
// invariant check, also in release builds, for conditions that are bugs.

#include <stdexcept>
#include <string>

namespace bws {

class Error : public std::runtime_error {
 public:
  // what() is read as a C string, so a NUL quoted from a file or a script
  // would end the message there (and hide the rest): it is kept as \x00.
  explicit Error(const std::string& message);
  explicit Error(const char* message) : std::runtime_error(message) {}
};

// "file:line: message", the shape editors and humans both read.
std::string where(const std::string& file, long line, const std::string& message);

// Throws "<context>: <field> (<value>) must be positive and finite" unless
// value > 0 and finite (NaN included); the value in %g form.
void require_positive_finite(double value, const std::string& context, const std::string& field);

[[noreturn]] void demand_failed(const char* condition, const char* file, int line);

}  // namespace bws

#define BWS_DEMAND(condition) \
  do {                        \
    if (!(condition)) ::bws::demand_failed(#condition, __FILE__, __LINE__); \
  } while (0)
