// The sandbox's budgeted library (bindings/lua/budgeted_library.c): string
// patterns and the table functions behave exactly as Lua's own, and the work
// they do in C counts toward the instruction budget, so a backtracking
// pattern or a huge table.move ends like an endless loop instead of hanging
// the session. The CPU-time backstop stops instructions that each do much
// C work on big strings.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <lua.hpp>

#include <string>

#include "bindings/lua_test_support.hpp"
#include "lua/sandbox.hpp"

namespace bws::test {
namespace {

using lua::LuaSandbox;
using lua::ProtocolRunner;
using lua::SandboxOptions;
using ::testing::HasSubstr;
using Status = ProtocolRunner::Status;

// Every call's results (or its error) as "type:value" text, one line each.
// Only strings, numbers, booleans and nil come back, so the text is the
// same in any two states that compute the same thing.
const char kCases[] = R"lua(
local out = {}
local function put(...)
  local t = {}
  for i = 1, select('#', ...) do
    local v = select(i, ...)
    t[#t + 1] = type(v) .. ":" .. tostring(v)
  end
  out[#out + 1] = table.concat(t, ",")
end
local function try(f, ...) put(pcall(f, ...)) end
local function each(s, p, init)
  local t = {}
  for a, b in string.gmatch(s, p, init) do t[#t + 1] = tostring(a) .. "|" .. tostring(b) end
  return table.concat(t, ";")
end
local function list(t) local r = {} for i = 1, #t do r[i] = tostring(t[i]) end return table.concat(r, " ") end

-- find / match: plain, specials, anchors, init, captures, classes, sets, quantifiers
try(string.find, "hello world", "o w")
try(string.find, "hello world", "o", 6)
try(string.find, "abcabc", "b", -2)
try(string.find, "abc", "b", 10)
try(string.find, "abc", "", 4)
try(string.find, "abc", "", 5)
try(string.find, "a.b", ".", 1, true)
try(string.find, "a+b", "+")
try(string.find, "a+b", "%+")
try(string.find, 12345, 34)
try(string.find, "abc", "^b")
try(string.find, "abc", "c$")
try(string.find, "a$c", "$c")
try(string.find, "hello", "()ll()")
try(string.find, "key = value", "(%w+)%s*=%s*(%w+)")
try(string.match, "key = value", "(%w+)%s*=%s*(%w+)")
try(string.match, "  trim me  ", "^%s*(.-)%s*$")
try(string.match, "x(a(b)c)y", "%b()")
try(string.match, 'he said "hi" ok', "([\"'])(.-)%1")
try(string.match, "2026-12-18", "(%d+)-(%d+)-(%d+)")
try(string.match, "id_42x", "[%a_][%w_]*")
try(string.match, "a]b", "[]]")
try(string.match, "a-b", "[a%-]+")
try(string.match, "f00dBEEF!", "%x+")
try(string.match, "ABCdef", "%u+")
try(string.match, "ABCdef", "%l+")
try(string.match, "a,b;c", "%p")
try(string.match, "tab\there", "%c")
try(string.match, "  x", "%S")
try(string.match, "abc123", "%D+")
try(string.match, "aaa", "a-")
try(string.match, "aaa", "a-$")
try(string.match, "aaa", "a*")
try(string.match, "baaa", "a+")
try(string.match, "color colour", "colou?r")
try(string.match, "hello", "(h)(e)(l)(l)(o)")
try(string.match, "hello", "()")
try(string.match, "THE (quick) fox", "%f[%a]%a+", 5)
try(string.match, "abc", ".", -1)
-- gmatch: captures, init (5.4), empty matches
put(each("one two three", "%a+"))
put(each("one two three", "%a+", 5))
put(each("k1=v1, k2=v2", "(%w+)=(%w+)"))
put(each("abc", ""))
put(each("aaa", "^a"))
put(each("x = 1", "()"))
-- gsub: string, %0 %1 %%, table, function, false/nil results, max count, anchors, empty pattern
try(string.gsub, "hello world", "o", "0")
try(string.gsub, "hello world", "(o)", "[%1]")
try(string.gsub, "hello", "", "-")
try(string.gsub, "abc", "%w", "%0%0")
try(string.gsub, "abc", "%w", "%%")
try(string.gsub, "aaaa", "a", "b", 2)
try(string.gsub, "aaaa", "^a", "b")
try(string.gsub, "x=1, y=2", "(%w+)=(%w+)", "%2=%1")
try(string.gsub, "$name is $age", "%$(%w+)", { name = "Ada", age = 36 })
try(string.gsub, "$name is $who", "%$(%w+)", { name = "Ada" })
try(string.gsub, "abc", "%w", function(c) return c:upper() .. "." end)
try(string.gsub, "abc", "%w", function(c) if c == "b" then return false end return "<" .. c .. ">" end)
try(string.gsub, "THE (quick) fox", "%f[%a]%a+", "W")
try(string.gsub, "hello world", "%s*$", "")
-- errors, with the library's own messages
try(string.find, "a", "%")
try(string.find, "a", "[a")
try(string.find, "a", "%f")
try(string.find, "a", "(a")
try(string.find, "a", "a)")
try(string.find, "a", "%1")
try(string.find, "aa", "(a)%2")
try(string.match, "a", "%b")
try(string.find, {}, "a")
try(string.gsub, "a", "a", true)
try(string.gsub, "abc", "%w", "%2")
try(string.gsub, "abc", "%w", "%x")
try(string.gsub, "abc", "%w", function() return {} end)
try(string.find, string.rep("a", 300), string.rep("a?", 300))
try(string.gmatch, "a")
-- the table functions: results, and their errors naming themselves
local t = { 3, 1, 2 }
table.sort(t); put(list(t))
table.sort(t, function(a, b) return a > b end); put(list(t))
table.insert(t, 1, 9); put(list(t))
table.insert(t, 7); put(list(t))
put(table.remove(t, 1)); put(list(t))
put(table.remove(t)); put(list(t))
put(table.remove({})); put(table.remove({}, 0))
put(list(table.move({ 1, 2, 3 }, 1, 3, 2)))
put(list(table.move({ 1, 2, 3 }, 2, 3, 1)))
put(list(table.move({ 1, 2, 3 }, 1, 3, 1, { 7, 8, 9, 10 })))
put(list(table.move({ 1, 2, 3 }, 3, 1, 1)))
try(table.insert, {}, 5, 1)
try(table.insert, {}, 1, 2, 3)
try(table.insert, 5, 1)
try(table.remove, { 1, 2 }, 7)
try(table.move, {}, 1, math.maxinteger, 2)
try(table.sort, { 3, 1, "x" })
try(table.sort, { 1, 2, 3 }, 5)
local proxy = setmetatable({}, { __len = function() return 3 end,
  __index = function(_, k) return k * 10 end, __newindex = function() end })
put(table.remove(proxy, 1))
put(list(table.move(proxy, 1, 3, 1, {})))
return table.concat(out, "\n")
)lua";

std::string run_in_lua(const char* code) {
  lua_State* L = luaL_newstate();
  luaL_openlibs(L);
  std::string out;
  if (luaL_loadstring(L, code) != LUA_OK || lua_pcall(L, 0, 1, 0) != LUA_OK) out = "ERROR ";
  out += lua_tostring(L, -1);
  lua_close(L);
  return out;
}

std::string run_in_sandbox(const char* code) {
  LuaSandbox sandbox;
  std::string out;
  const std::string error = sandbox.protect([&](lua_State* L) {
    sandbox.push_environment(L);
    sandbox.load_chunk(L, code, std::strlen(code), "cases.lua");
    lua_call(L, 0, 1);
    out = lua_tostring(L, -1);
  });
  return error.empty() ? out : "ERROR " + error;
}

// Differential: the same calls in a plain Lua 5.4 state with its own
// string and table libraries, and in the sandbox with the budgeted ones.
TEST(BudgetedLibrary, PatternsAndTableFunctionsGiveWhatLuasOwnLibraryGives) {
  const std::string reference = run_in_lua(kCases);
  ASSERT_EQ(reference.rfind("ERROR", 0), std::string::npos) << reference;
  const std::string sandboxed = run_in_sandbox(kCases);
  EXPECT_EQ(sandboxed, reference);
  // The cases did reach the library's errors (a test that cannot fail otherwise).
  EXPECT_THAT(reference, HasSubstr("malformed pattern (missing ']')"));
  EXPECT_THAT(reference, HasSubstr("bad argument #2 to 'table.insert' (position out of bounds)"));
  EXPECT_THAT(reference, HasSubstr("destination wrap around"));
}

class BudgetedLibraryTest : public ::testing::Test {
 protected:
  TempDir dir{"bws-lua-budget"};
  FakeHost host;

  // Runs one step of `text` as a protocol; returns the runner's error.
  std::string step(const std::string& text, SandboxOptions options) {
    path = write_file(dir.path() / "p.lua", text);
    ProtocolRunner runner(host, std::move(options));
    runner.start(path);
    if (runner.status() == Status::Running) runner.step(0.0);
    EXPECT_EQ(runner.status(), Status::Error) << text;
    return runner.error();
  }
  static SandboxOptions budget(std::uint64_t instructions) {
    SandboxOptions o;
    o.instruction_budget = instructions;
    return o;
  }
  std::string path;
};

constexpr const char* kLibraryBudget =
    "instruction budget of 100000 exceeded (string pattern matching and table.insert/remove/move/sort count "
    "toward it)";

TEST_F(BudgetedLibraryTest, ABacktrackingPatternEndsOnTheBudgetInEveryPatternFunction) {
  // O(n^9) backtracking: without the charge each call ran for hours inside C.
  const std::string subject = "local s = string.rep('a', 5000)\nlocal p = string.rep('.-', 9) .. 'b'\n";
  for (const char* call : {"string.find(s, p)", "string.match(s, p)", "for _ in string.gmatch(s, p) do end",
                           "string.gsub(s, p, '')", "s:find(p)"}) {
    const std::string error = step(subject + call + "\n", budget(100000));
    EXPECT_EQ(error, path + ":3: " + kLibraryBudget) << call;
  }
}

TEST_F(BudgetedLibraryTest, PcallCannotSwallowAPatternOverTheBudget) {
  const std::string error = step(
      "local s = string.rep('a', 5000)\n"
      "while true do pcall(string.find, s, string.rep('.-', 9) .. 'b') end\n",
      budget(100000));
  EXPECT_EQ(error, path + ":2: " + kLibraryBudget);
}

TEST_F(BudgetedLibraryTest, APlainFindIsChargedForWhatItCompares) {
  // 1e6 candidate positions, each a 10 kB memcmp: 1.6e8 steps.
  const std::string error = step(
      "local s = string.rep('a', 1000000)\nlocal n = string.rep('a', 10000) .. 'b'\n"
      "string.find(s, n, 1, true)\n",
      budget(100000));
  EXPECT_EQ(error, path + ":3: " + kLibraryBudget);
}

TEST_F(BudgetedLibraryTest, TableLoopsAreChargedTheirLength) {
  const std::string big = "local t = table.pack(string.byte(string.rep('x', 10000), 1, -1))\n";
  const struct {
    std::string script;
    int line;
  } cases[] = {
      // 10^12 moves of nil: no memory, no instructions, hours of C.
      {"table.move({}, 1, 1e12, 2)\n", 1},
      // A string passes table.move's check (its metatable has __index).
      {"table.move('abc', 1, 1e12, 1, {})\n", 1},
      // 30 inserts or removes at the front of 10^4 elements: 3e5 moves.
      {big + "for i = 1, 30 do table.insert(t, 1, i) end\n", 2},
      {big + "for i = 1, 30 do table.remove(t, 1) end\n", 2},
      // Sorting 10^4 elements is charged about 10^4 x 14 steps.
      {big + "table.sort(t)\n", 2},
      // __len is what the library loops to.
      {"table.insert(setmetatable({}, {__len = function() return 1e9 end}), 1, 0)\n", 1},
  };
  for (const auto& c : cases) {
    const std::string error = step(c.script, budget(100000));
    EXPECT_EQ(error, path + ":" + std::to_string(c.line) + ": " + kLibraryBudget) << c.script;
  }
}

TEST_F(BudgetedLibraryTest, OrdinaryUseFitsTheDefaultBudget) {
  // What a protocol does with strings and tables stays far inside 4 M.
  const std::string p = write_file(dir.path() / "ok.lua",
                                   "local t = {}\n"
                                   "for i = 1, 2000 do table.insert(t, 1, i) end\n"
                                   "table.sort(t)\n"
                                   "local s = string.rep('speed=1.2; ratio=0.4; ', 2000)\n"
                                   "local n = 0\n"
                                   "for k, v in s:gmatch('(%w+)=([%d.]+)') do n = n + 1 end\n"
                                   "assert(n == 4000 and t[1] == 1)\n"
                                   "assert(select(2, s:gsub('ratio', 'beta')) == 2000)\n");
  ProtocolRunner runner(host);
  runner.start(p);
  run_steps(runner, host, 5);
  EXPECT_EQ(runner.error(), "");
  EXPECT_EQ(runner.status(), Status::Finished);
}

TEST_F(BudgetedLibraryTest, InstructionsThatEachDoMuchCWorkMeetTheCpuTimeBackstop) {
  // Comparing two distinct 4 MB strings is one instruction and a 4 MB memcmp:
  // the count cannot weigh it, CPU time does.
  SandboxOptions o;
  o.cpu_time_limit_s = 0.2;
  const std::string error = step(
      "local a, b = string.rep('x', 4e6) .. 'a', string.rep('x', 4e6) .. 'b'\n"
      "while true do local _ = a == b end\n",
      o);
  EXPECT_EQ(error, path + ":2: the script used more than 0.2 s of CPU time in one step (library work on large "
                          "data, which the instruction budget does not see) and was stopped");
}

// A binding holds the host's C++ objects while it builds its result; a
// memory error there would unwind past their destructors (longjmp), and a
// script could repeat it under pcall to leak the engine's heap. Within a
// BindingAllocation (what every host call of the API runs in) an allocation
// at the cap still succeeds; the next one outside it meets the cap.
TEST(BindingAllocation, LetsABindingPassTheMemoryCapByItsReserveOnly) {
  SandboxOptions o;
  o.memory_limit_bytes = std::size_t{4} << 20;
  o.instruction_budget = 50'000'000;
  LuaSandbox sandbox(o);
  const char fill[] =
      "local hog = {}\n"
      "for _, size in ipairs({4096, 256, 16}) do\n"
      "  pcall(function() while true do hog[#hog + 1] = string.rep('x', size) .. #hog end end)\n"
      "end\n"
      "return hog\n";
  ASSERT_EQ(sandbox.protect([&](lua_State* L) {
    sandbox.push_environment(L);
    sandbox.load_chunk(L, fill, std::strlen(fill), "fill.lua");
    lua_call(L, 0, 1);
    lua_setfield(L, LUA_REGISTRYINDEX, "hog");  // kept alive: the heap stays full
  }),
            "");
  const auto make_result = [](lua_State* L) { lua_createtable(L, 0, 2000); };  // ~64 kB
  EXPECT_EQ(sandbox.protect(make_result), "memory cap of 4194304 bytes exceeded");
  EXPECT_EQ(sandbox.protect([&](lua_State* L) {
    const lua::BindingAllocation reserve(L);
    make_result(L);
  }),
            "");
  EXPECT_GT(sandbox.memory_used(), o.memory_limit_bytes);
  EXPECT_LE(sandbox.memory_used(), o.memory_limit_bytes + lua::BindingAllocation::kBindingReserveBytes);
  EXPECT_EQ(sandbox.protect(make_result), "memory cap of 4194304 bytes exceeded");
}

}  // namespace
}  // namespace bws::test
