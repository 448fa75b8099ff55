#pragma once
// Errors. Argument and input checks throw bws::Error with a message that names
// the bad value (and file/line where there is one). BWS_DEMAND is an always-on
// invariant check, also in release builds, for conditions that are bugs.

#include <stdexcept>
#include <string>

namespace bws {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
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
