#include "core/error.hpp"

#include <cstdio>
#include <cstdlib>

namespace bws {

std::string where(const std::string& file, long line, const std::string& message) {
  if (line > 0) return file + ":" + std::to_string(line) + ": " + message;
  return file + ": " + message;
}

void demand_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "bws: invariant failed: %s at %s:%d\n", condition, file, line);
  std::abort();
}

}  // namespace bws
