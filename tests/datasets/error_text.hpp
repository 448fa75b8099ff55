#pragma once
// The message of the bws::Error that f throws, or "(no error)": lets tests
// compare error texts with EXPECT_EQ.
#include "core/error.hpp"

#include <functional>
#include <string>

namespace bws::datasets::test {

inline std::string message(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace bws::datasets::test
