#pragma once
// Runs the Lua library tests (scripts/lib/tests/*_test.lua) in the engine's
// sandbox with a FakeHost: each file runs as a protocol (bws.wait.* steps a
// 0.1 s clock, and every second a gait cycle of each leg
// finishes and is delivered to bws.on_cycle) with three extra globals, expect_eq(actual, expected [, what]),
// expect_near(actual, expected, tolerance [, what]) and
// expect_error(fn, substring). A failed expectation does not stop the file;
// a script error does.

#include <ostream>
#include <string>

namespace bws::test {

struct LuaLibTestResult {
  int files = 0;
  int failed_files = 0;
  int checks = 0;
  int failures = 0;
};

// Runs every *_test.lua in dir (sorted) with require reaching lib_dir; writes
// one PASS/FAIL line per file and each failure ("file:line: ...") to out.
LuaLibTestResult run_lua_lib_tests(const std::string& dir, const std::string& lib_dir, std::ostream& out);

}  // namespace bws::test
