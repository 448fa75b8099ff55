// The Lua library test runner reports failed expectations with their line, and
// passes a file whose expectations hold.

#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "bindings/lua_lib_testing.hpp"
#include "bindings/lua_test_support.hpp"

namespace bws::test {
namespace {

using ::testing::HasSubstr;

TEST(LuaLibTesting, ReportsFailuresWithLinesAndPassesGoodFiles) {
  TempDir dir{"bws-lua-lib"};
  const std::string good = write_file(dir.path() / "tests" / "a_test.lua",
                                      "expect_eq({1, {x = 2}}, {1, {x = 2}})\n"
                                      "expect_near(0.1 + 0.2, 0.3, 1e-12)\n"
                                      "expect_error(function() error('boom') end, 'boom')\n");
  const std::string bad = write_file(dir.path() / "tests" / "b_test.lua",
                                     "expect_eq(1 + 1, 3, 'sum')\n"
                                     "expect_near(1.0, 1.1, 0.01)\n"
                                     "expect_error(function() end, 'x')\n"
                                     "bws.wait.seconds(0.5)\n"
                                     "expect_eq({1, 2}, {1, 3})\n");
  std::ostringstream out;
  const LuaLibTestResult r = run_lua_lib_tests((dir.path() / "tests").string(), dir.path().string(), out);
  EXPECT_EQ(r.files, 2);
  EXPECT_EQ(r.failed_files, 1);
  EXPECT_EQ(r.checks, 7);
  EXPECT_EQ(r.failures, 4);
  EXPECT_THAT(out.str(), HasSubstr("PASS " + good + " (3 checks)"));
  EXPECT_THAT(out.str(), HasSubstr("FAIL " + bad + " (4 checks)"));
  EXPECT_THAT(out.str(), HasSubstr(bad + ":1: expect_eq failed (sum): expected 3, got 2"));
  EXPECT_THAT(out.str(), HasSubstr(bad + ":2: expect_near failed: expected 1.1 +- 0.01, got 1"));
  EXPECT_THAT(out.str(), HasSubstr(bad + ":3: expect_error failed: no error (wanted one containing \"x\")"));
  EXPECT_THAT(out.str(), HasSubstr(bad + ":5: expect_eq failed: expected table: "));
}

}  // namespace
}  // namespace bws::test
