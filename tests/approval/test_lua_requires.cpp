// The static require scan: every literal form is found with its line, and
// nothing inside comments or strings, or a field called require, is.
#include "approval/lua_requires.hpp"
#include "core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

using namespace bws;
using namespace bws::approval;
using ::testing::HasSubstr;

namespace {

std::string names(const std::string& source) {
  std::string out;
  for (const RequireCall& c : scan_requires(source, "p.lua")) out += c.module + "@" + std::to_string(c.line) + " ";
  return out;
}

std::string scan_error(const std::string& source) {
  try {
    scan_requires(source, "p.lua");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(LuaRequires, EveryLiteralForm) {
  EXPECT_EQ(names("local a = require \"a\"\nlocal b = require 'b'\nlocal c = require(\"c.d\")\n"
                  "local e = require [[e]]\nlocal f = require ( 'f' )\nlocal g = require[==[g]==]\n"),
            "a@1 b@2 c.d@3 e@4 f@5 g@6 ");
  EXPECT_EQ(names("local x = require\n  \"spread\"\n"), "spread@1 ");
}

TEST(LuaRequires, CommentsStringsAndFieldsAreNotCalls) {
  EXPECT_EQ(names("-- require \"no1\"\n"
                  "--[[ require \"no2\"\n require 'no3' ]]\n"
                  "--[==[ ]] require \"no4\" ]==]\n"
                  "local s = \"require 'no5'\"\n"
                  "local t = 'it\\'s require(\"no6\")'\n"
                  "local u = [[\nrequire \"no7\"\n]]\n"
                  "local v = obj.require(name) + obj:require(x)\n"
                  "local w = require \"yes\"\n"),
            "yes@11 ");
  EXPECT_EQ(names("local n = 0x1e + 3e-2 local r = require 'after_numbers'"), "after_numbers@1 ");
  EXPECT_EQ(names("local requirement = 1\nlocal my_require = 2\n"), "");
}

TEST(LuaRequires, NonLiteralRequireNamesFileAndLine) {
  const std::string why = "require needs a string literal module name (require \"name\") so the approval can pin it";
  EXPECT_EQ(scan_error("\n\nlocal m = require(name)\n"), "p.lua:3: " + why);
  EXPECT_EQ(scan_error("local m = require(\"a\" .. b)\n"), "p.lua:1: " + why);
  EXPECT_EQ(scan_error("local m = require{\"a\"}\n"), "p.lua:1: " + why);
  EXPECT_EQ(scan_error("local r = require\nreturn r(\"a\")\n"), "p.lua:1: " + why);
  EXPECT_EQ(scan_error("x = 1\nrequire \"../etc/passwd\"\n"),
            "p.lua:2: require \"../etc/passwd\": module name must be dotted identifiers ([A-Za-z0-9_]+ joined by '.')");
  EXPECT_EQ(scan_error("a = 1\nlocal s = \"unfinished\n"), "p.lua:2: unfinished string");
  EXPECT_EQ(scan_error("--[[ never closed\n\n"), "p.lua:1: unfinished long comment");
}

TEST(LuaRequires, LinesCountInsideLongStringsAndComments) {
  EXPECT_EQ(names("--[[\n\n]]\nlocal s = [[\n\n]]\nrequire 'x'\n"), "x@7 ");
}

TEST(LuaRequires, ModulePaths) {
  EXPECT_EQ(module_path("gait.phases"), "scripts/lib/gait/phases.lua");
  EXPECT_EQ(module_path("util"), "scripts/lib/util.lua");
  for (const char* bad : {"", ".a", "a.", "a..b", "a/b", "a-b", "a b"}) EXPECT_FALSE(valid_module_name(bad)) << bad;
  try {
    module_path("a/../b");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("module name 'a/../b' must be dotted identifiers"));
  }
}
