#include "core/error.hpp"

#include "core/text.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace bws {

namespace {
std::string nul_escaped(std::string message) {
  escape_nul(message);
  return message;
}
}  // namespace

Error::Error(const std::string& message) : std::runtime_error(nul_escaped(message)) {}

std::string where(const std::string& file, long line, const std::string& message) {
  if (line > 0) return file + ":" + std::to_string(line) + ": " + message;
  return file + ": " + message;
}

void require_positive_finite(double value, const std::string& context, const std::string& field) {
  if (value > 0.0 && std::isfinite(value)) return;
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  throw Error(context + ": " + field + " (" + text + ") must be positive and finite");
}

void demand_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "bws: invariant failed: %s at %s:%d\n", condition, file, line);
  std::abort();
}

}  // namespace bws
