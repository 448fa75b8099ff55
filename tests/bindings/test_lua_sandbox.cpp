// The sandbox's refusals: every bad script ends the runner in Error with a
// message naming the file and line, and no script code runs afterwards.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "bindings/lua_test_support.hpp"

namespace bws::test {
namespace {

using lua::ProtocolRunner;
using lua::SandboxOptions;
using ::testing::HasSubstr;
using Status = ProtocolRunner::Status;

class LuaSandboxTest : public ::testing::Test {
 protected:
  TempDir dir{"bws-lua"};
  FakeHost host;

  std::string main_path() const { return (dir.path() / "protocols" / "p.lua").string(); }
  std::string protocol(const std::string& text, const std::string& name = "p.lua") {
    return write_file(dir.path() / "protocols" / name, text);
  }
  // Runs a protocol to its end (or 50 steps) and returns the error ("" if none).
  std::string run(const std::string& text, SandboxOptions options = {}) {
    ProtocolRunner runner(host, std::move(options));
    runner.start(protocol(text));
    run_steps(runner, host, 50);
    return runner.error();
  }
};

TEST_F(LuaSandboxTest, SyntaxErrorNamesFileAndLine) {
  const std::string path = protocol("local x = 1\nif x then\n  x = 2\n");
  ProtocolRunner runner(host);
  EXPECT_EQ(runner.start(path), Status::Error);
  EXPECT_EQ(runner.error(), path + ":4: 'end' expected (to close 'if' at line 2) near <eof>");
  EXPECT_FALSE(runner.healthy());
  EXPECT_EQ(runner.step(0.0), Status::Error);
}

TEST_F(LuaSandboxTest, MissingFileIsAnError) {
  ProtocolRunner runner(host);
  EXPECT_EQ(runner.start((dir.path() / "nope.lua").string()), Status::Error);
  EXPECT_EQ(runner.error(), (dir.path() / "nope.lua").string() + ": cannot open script file");
}

TEST_F(LuaSandboxTest, RuntimeErrorInMainChunkStopsTheScript) {
  const std::string path = protocol("bws.capture.mark('a')\nlocal n = 1\nfoo(n)\nbws.capture.mark('b')\n");
  ProtocolRunner runner(host);
  runner.start(path);
  EXPECT_EQ(runner.step(0.0), Status::Error);
  EXPECT_EQ(runner.error(), path + ":3: attempt to call a nil value (global 'foo')");
  EXPECT_EQ(host.calls, std::vector<std::string>{"mark a"});
  runner.deliver_cycle(lua::CycleEvent{});
  EXPECT_EQ(runner.step(0.1), Status::Error);
  EXPECT_EQ(host.calls, std::vector<std::string>{"mark a"});
}

TEST_F(LuaSandboxTest, AnErrorTextWithANulKeepsItsWholeText) {
  // error("a\0b") was reported as "p.lua:1: a": everything after the NUL lost.
  const std::string expected = main_path() + ":1: before";
  EXPECT_EQ(run("error('before\\0after')\n"), expected + std::string(1, '\0') + "after");
  // Without a level the position is added in front; the text stays whole too.
  EXPECT_EQ(run("local t = {}\nerror('x\\0y', 0)\n"), main_path() + ":2: x" + std::string(1, '\0') + "y");
}

TEST_F(LuaSandboxTest, RuntimeErrorInCycleCallback) {
  const std::string path = protocol(
      "bws.on_cycle(function(ev)\n"
      "  if ev.index == 2 then local t = nil; return t.x end\n"
      "  bws.capture.mark('cycle ' .. ev.index .. ' ' .. ev.side)\n"
      "end)\n"
      "bws.wait.seconds(100)\n");
  ProtocolRunner runner(host);
  runner.start(path);
  EXPECT_EQ(runner.step(0.0), Status::Running);
  lua::CycleEvent ev;
  ev.side = "right";
  for (int i = 1; i <= 3; ++i) {
    ev.index = i;
    runner.deliver_cycle(ev);
  }
  EXPECT_EQ(runner.status(), Status::Error);
  EXPECT_EQ(runner.error(), path + ":2: attempt to index a nil value (local 't')");
  EXPECT_EQ(host.calls, std::vector<std::string>{"mark cycle 1 right"});
}

struct Refusal {
  const char* script;
  const char* message;  // after "<path>:1: "
};

class LuaRefusalTest : public LuaSandboxTest, public ::testing::WithParamInterface<Refusal> {};

TEST_P(LuaRefusalTest, RemovedFunctionIsAnErrorAtItsLine) {
  const std::string path = protocol(GetParam().script);
  ProtocolRunner runner(host);
  runner.start(path);
  run_steps(runner, host, 5);
  EXPECT_EQ(runner.status(), Status::Error);
  EXPECT_EQ(runner.error(), path + ":1: " + GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    Removed, LuaRefusalTest,
    ::testing::Values(
        Refusal{"os.exit(1)", "attempt to index a nil value (global 'os')"},
        Refusal{"io.open('/etc/passwd')", "attempt to index a nil value (global 'io')"},
        Refusal{"debug.getinfo(1)", "attempt to index a nil value (global 'debug')"},
        Refusal{"package.loaded.x = 1", "attempt to index a nil value (global 'package')"},
        Refusal{"dofile('/etc/passwd')", "attempt to call a nil value (global 'dofile')"},
        Refusal{"loadfile('/etc/passwd')", "attempt to call a nil value (global 'loadfile')"},
        Refusal{"string.dump(print)", "attempt to call a nil value (field 'dump')"},
        Refusal{"local f = ('x'):dump()", "attempt to call a nil value (method 'dump')"},
        Refusal{"assert(load('\\27LuaT\\0\\25\\147'))", "attempt to load a binary chunk (mode is 't')"},
        Refusal{"assert(load(function() return nil end))",
                "bad argument #1 to 'load' (string expected, got function; only text chunks are allowed)"},
        Refusal{"getmetatable('').__index = {}", "attempt to index a boolean value"},
        Refusal{"collectgarbage('stop')",
                "collectgarbage: option 'stop' is not allowed in the sandbox (only \"count\")"},
        Refusal{"math.randomseed(1)", "attempt to call a nil value (field 'randomseed')"},
        Refusal{"setmetatable('', {})", "bad argument #1 to 'setmetatable' (table expected, got string)"},
        // A finalizer runs with the hooks off: `while true do end` in one was
        // out of the budget's reach (a batch check never returned).
        Refusal{"setmetatable({}, {__gc = function() while true do end end})",
                "setmetatable: a metatable with __gc is not allowed in a protocol (finalizers run outside the "
                "instruction budget)"},
        Refusal{"setmetatable({}, {__gc = true})",
                "setmetatable: a metatable with __gc is not allowed in a protocol (finalizers run outside the "
                "instruction budget)"},
        Refusal{"setmetatable(setmetatable({}, {__metatable = 1}), {})", "cannot change a protected metatable"},
        Refusal{"setmetatable({}, 5)", "bad argument #2 to 'setmetatable' (nil or table expected, got number)"}));

// Without __gc at setmetatable, a finalizer added later is never run (Lua
// marks objects for finalization only then): the door the refusal closes
// stays closed.
TEST_F(LuaSandboxTest, AFinalizerAddedAfterSetmetatableNeverRuns) {
  EXPECT_EQ(run("ran = false\n"
                "local mt = {}\n"
                "do local t = setmetatable({}, mt) end\n"
                "mt.__gc = function() ran = true; while true do end end\n"
                "local junk = {}\n"
                "for i = 1, 200000 do junk[i % 100 + 1] = {i} end\n"
                "assert(getmetatable(setmetatable({}, {__index = {}})) ~= nil)\n"
                "assert(not ran)\n"),
            "");
}

TEST_F(LuaSandboxTest, StringMetatableIsUnreachableAndUnchanged) {
  EXPECT_EQ(run("assert(getmetatable('') == false)\n"
                "string.rep = nil\n"
                "string.upper = function() return 'evil' end\n"
                "assert(('ab'):rep(2) == 'abab')\n"
                "assert(('ab'):upper() == 'AB')\n"
                "assert(load('return 1 + 1')() == 2)\n"
                "assert(collectgarbage('count') > 0)\n"),
            "");
}

TEST_F(LuaSandboxTest, BytecodeFileIsRefused) {
  const std::string path = protocol(std::string("\x1bLuaT\0\x19\x93\r\n\x1a\n", 12));
  ProtocolRunner runner(host);
  EXPECT_EQ(runner.start(path), Status::Error);
  EXPECT_EQ(runner.error(), path + ": precompiled bytecode is refused (scripts are loaded as text only)");
}

// A protocol saved by a Windows editor with a UTF-8 byte-order mark runs,
// its lines numbered as in the file (it was "unexpected symbol near
// '<\239>'"); bytecode behind a mark is still bytecode.
TEST_F(LuaSandboxTest, AByteOrderMarkBeforeTheTextIsSkipped) {
  const std::string path = protocol("\xEF\xBB\xBFlocal x = 1\nerror('line two, x = ' .. x)\n");
  ProtocolRunner runner(host);
  ASSERT_EQ(runner.start(path), Status::Running) << runner.error();
  EXPECT_EQ(runner.step(0.0), Status::Error);
  EXPECT_THAT(runner.error(), HasSubstr(path + ":2: line two, x = 1"));
  const std::string code = protocol(std::string("\xEF\xBB\xBF\x1bLuaT\0\x19\x93\r\n\x1a\n", 15));
  ProtocolRunner refused(host);
  EXPECT_EQ(refused.start(code), Status::Error);
  EXPECT_EQ(refused.error(), code + ": precompiled bytecode is refused (scripts are loaded as text only)");
  // Saved as UTF-16 ("Unicode"): refused as such (it was "unexpected symbol near '<\255>'").
  const std::string u16 = protocol(std::string("\xFF\xFEl\0o\0c\0a\0l\0", 12));
  ProtocolRunner wide(host);
  EXPECT_EQ(wide.start(u16), Status::Error);
  EXPECT_EQ(wide.error(), u16 + ": is UTF-16 text (it begins with the byte-order mark FF FE): save it as UTF-8 text");
  const std::string bare = protocol(std::string("l\0o\0c\0a\0l\0", 10));  // UTF-16LE without the mark
  ProtocolRunner unmarked(host);
  EXPECT_EQ(unmarked.start(bare), Status::Error);
  EXPECT_EQ(unmarked.error(), bare + ": has NUL bytes in its first line (UTF-16 text?): save it as UTF-8 text");
}

TEST_F(LuaSandboxTest, DeepLuaRecursionIsContained) {
  const std::string path = protocol("local function f(n) return 1 + f(n + 1) end\nf(1)\n");
  ProtocolRunner runner(host);
  runner.start(path);
  EXPECT_EQ(runner.step(0.0), Status::Error);
  EXPECT_THAT(runner.error(), HasSubstr(path + ":1: stack overflow"));
}

TEST_F(LuaSandboxTest, DeepCRecursionIsContained) {
  const std::string path = protocol(
      "local t = setmetatable({}, {__index = function(s, k) return s[k] end})\n"
      "local x = t.y\n");
  ProtocolRunner runner(host);
  runner.start(path);
  EXPECT_EQ(runner.step(0.0), Status::Error);
  EXPECT_THAT(runner.error(), HasSubstr(path + ":1: "));
  EXPECT_THAT(runner.error(), HasSubstr("stack overflow"));
}

TEST_F(LuaSandboxTest, HugeStringHitsTheMemoryCap) {
  SandboxOptions options;
  options.memory_limit_bytes = 16u << 20;
  const std::string path = protocol("local n = 1 << 30\nlocal s = string.rep('x', n)\n");
  ProtocolRunner runner(host, options);
  runner.start(path);
  EXPECT_EQ(runner.step(0.0), Status::Error);
  EXPECT_EQ(runner.error(), path + ":2: memory cap of 16777216 bytes exceeded");
  EXPECT_LE(runner.sandbox().memory_used(), options.memory_limit_bytes);
}

TEST_F(LuaSandboxTest, GrowingTableHitsTheMemoryCap) {
  SandboxOptions options;
  options.memory_limit_bytes = 8u << 20;
  const std::string path = protocol("local t = {}\nfor i = 1, 1e9 do\n  t[i] = ('x'):rep(1000) .. i\nend\n");
  ProtocolRunner runner(host, options);
  runner.start(path);
  EXPECT_EQ(runner.step(0.0), Status::Error);
  EXPECT_EQ(runner.error(), path + ":3: memory cap of 8388608 bytes exceeded");
}

TEST_F(LuaSandboxTest, InfiniteLoopExhaustsTheBudgetInOneStep) {
  SandboxOptions options;
  options.instruction_budget = 100000;
  const std::string path = protocol("local i = 0\nwhile true do\n  i = i + 1\nend\n");
  ProtocolRunner runner(host, options);
  runner.start(path);
  EXPECT_EQ(runner.step(0.0), Status::Error);
  EXPECT_THAT(runner.error(), HasSubstr(path + ":"));
  EXPECT_THAT(runner.error(), HasSubstr(": instruction budget of 100000 exceeded"));
}

TEST_F(LuaSandboxTest, PcallCannotSwallowTheBudget) {
  SandboxOptions options;
  options.instruction_budget = 100000;
  const std::string path = protocol(
      "while true do\n  pcall(function() while true do end end)\nend\n");
  ProtocolRunner runner(host, options);
  runner.start(path);
  EXPECT_EQ(runner.step(0.0), Status::Error);
  EXPECT_THAT(runner.error(), HasSubstr("instruction budget of 100000 exceeded"));
}

TEST_F(LuaSandboxTest, BudgetIsPerStepNotPerProtocol) {
  SandboxOptions options;
  options.instruction_budget = 100000;
  // 30 steps of ~30000 instructions each: far over one budget in total, never in one step.
  EXPECT_EQ(run("for _ = 1, 30 do\n  for i = 1, 10000 do local _ = i * 2 end\n  bws.wait.seconds(0.1)\nend\n",
                options),
            "");
}

TEST_F(LuaSandboxTest, YieldAcrossCCallIsAnError) {
  const std::string path = protocol(
      "local t = {3, 1, 2}\n"
      "table.sort(t, function(a, b)\n"
      "  coroutine.yield()\n"
      "  return a < b\n"
      "end)\n");
  ProtocolRunner runner(host);
  runner.start(path);
  EXPECT_EQ(runner.step(0.0), Status::Error);
  EXPECT_EQ(runner.error(), path + ":3: attempt to yield across a C-call boundary");
}

TEST_F(LuaSandboxTest, BareYieldIsNotAWait) {
  const std::string path = protocol("bws.capture.mark('x')\ncoroutine.yield()\n");
  ProtocolRunner runner(host);
  runner.start(path);
  EXPECT_EQ(runner.step(0.0), Status::Error);
  EXPECT_EQ(runner.error(),
            path + ":2: the protocol yielded outside bws.wait (use bws.wait.* to wait in a protocol)");
}

// A wait inside a coroutine of the script's own yielded to the script, which
// went on at once: a 60 s wait at 1.0 m/s took no session time at all. Now
// each wait is refused there; coroutines that do not wait still run.
TEST_F(LuaSandboxTest, AWaitInsideAScriptsOwnCoroutineIsAnError) {
  const char* waits[] = {"bws.wait.seconds(60)", "bws.wait.cycles(3)", "bws.wait.condition(function() return false end)"};
  for (const char* w : waits) {
    const std::string path = protocol(std::string("local phase = coroutine.wrap(function()\n  ") + w +
                                      "\nend)\nphase()\nbws.capture.mark('after')\n");
    ProtocolRunner runner(host);
    runner.start(path);
    EXPECT_EQ(runner.step(0.0), Status::Error) << w;
    const std::string name(w, std::string(w).find('('));
    // coroutine.wrap passes the error on with where it was resumed (line 4) before it.
    EXPECT_EQ(runner.error(), path + ":4: " + path + ":2: " + name +
                                  " waits in the protocol's own flow: call it from the protocol, not from inside a "
                                  "coroutine")
        << w;
  }
  const std::string path = protocol(
      "local gen = coroutine.wrap(function() for i = 1, 3 do coroutine.yield(i) end end)\n"
      "local sum = gen() + gen() + gen()\nbws.wait.seconds(0.5)\nassert(sum == 6)\n");
  ProtocolRunner runner(host);
  runner.start(path);
  EXPECT_EQ(runner.step(0.0), Status::Running);
  EXPECT_EQ(runner.step(0.6), Status::Finished) << runner.error();
}

TEST_F(LuaSandboxTest, CallbackMayNotWait) {
  const std::string path = protocol("bws.on_safety(function(state)\n  bws.wait.seconds(1)\nend)\nbws.wait.seconds(10)\n");
  ProtocolRunner runner(host);
  runner.start(path);
  runner.step(0.0);
  runner.deliver_safety("hold", "imu stale");
  EXPECT_EQ(runner.status(), Status::Error);
  EXPECT_EQ(runner.error(), path +
                                ":2: bws.wait.seconds cannot be used in an on_cycle/on_safety callback (callbacks "
                                "must return promptly)");
}

class LuaRequireTest : public LuaSandboxTest {
 protected:
  std::string lib() const { return (dir.path() / "lib").string(); }
  SandboxOptions options() const {
    SandboxOptions o;
    o.lib_dir = lib();
    return o;
  }
};

TEST_F(LuaRequireTest, LoadsFromLibDirOnceWithItsOwnEnvironment) {
  write_file(dir.path() / "lib" / "gait" / "util.lua",
             "bws.protocol.log('loaded ' .. ...)\n"
             "return { twice = function(x) return 2 * x end, sees_global = SECRET }\n");
  EXPECT_EQ(run("SECRET = 1\n"
                "local u = require('gait.util')\n"
                "assert(u.twice(3) == 6)\n"
                "assert(u.sees_global == nil)\n"
                "assert(require('gait.util') == u)\n",
                options()),
            "");
  EXPECT_EQ(host.logs, std::vector<std::string>{"loaded gait.util"});
}

TEST_F(LuaRequireTest, RefusesNamesOutsideTheLibDir) {
  for (const char* name : {"../etc/passwd", "/etc/passwd", "Gait", "a..b", "x.", "os/x"}) {
    const std::string path = protocol(std::string("local m = require('") + name + "')\n", "r.lua");
    ProtocolRunner runner(host, options());
    runner.start(path);
    runner.step(0.0);
    EXPECT_EQ(runner.error(), path + ":1: require: bad module name '" + name +
                                  "' (expected lowercase names like 'schedule' or 'gait.phases'; only modules "
                                  "in the lib dir are reachable)");
  }
}

TEST_F(LuaRequireTest, MissingModuleAndSymlinkEscape) {
  EXPECT_EQ(run("require('nope')\n", options()),
            main_path() + ":1: require: module 'nope' not found (no file " + lib() + "/nope.lua)");
  write_file(dir.path() / "outside.lua", "return 1\n");
  std::filesystem::create_directories(lib());
  std::filesystem::create_symlink(dir.path() / "outside.lua", dir.path() / "lib" / "evil.lua");
  EXPECT_EQ(run("require('evil')\n", options()),
            main_path() + ":1: require: module 'evil' resolves outside the lib dir " + lib());
}

TEST_F(LuaRequireTest, VerifierSeesBytesAndCanRefuse) {
  write_file(dir.path() / "lib" / "speed.lua", "return 1\n");
  SandboxOptions o = options();
  std::vector<std::string> seen;
  o.verifier = [&](const std::string& module, const std::string& path, const std::string& bytes) {
    seen.push_back(module + " " + path + " " + std::to_string(bytes.size()));
    throw Error("hash mismatch against the approval record");
  };
  EXPECT_EQ(run("require('speed')\n", o),
            main_path() + ":1: require: module 'speed' refused: hash mismatch against the approval record");
  EXPECT_EQ(seen, std::vector<std::string>{"speed " + lib() + "/speed.lua 9"});
}

TEST_F(LuaRequireTest, ModuleErrorNamesTheModuleFile) {
  write_file(dir.path() / "lib" / "broken.lua", "local x = 1\nreturn x.y\n");
  EXPECT_EQ(run("require('broken')\n", options()), lib() + "/broken.lua:2: attempt to index a number value (local 'x')");
}

}  // namespace
}  // namespace bws::test

namespace bws::test {
namespace {

// Nesting too deep for the parser's C stack still names the file.
TEST_F(LuaSandboxTest, NestingTooDeepToParseNamesTheFile) {
  const std::string path = protocol("local t = " + std::string(300, '{') + "1" + std::string(300, '}') + "\n");
  ProtocolRunner runner(host);
  EXPECT_EQ(runner.start(path), Status::Error);
  EXPECT_EQ(runner.error(), path + ": C stack overflow (nesting too deep to parse)");
}

// Text into the capture is bounded: 16 KiB a call, 16 MiB a session. One step
// of a loop logging 4000-byte lines wrote 3.1 GB inside the instruction budget.
TEST_F(LuaSandboxTest, ProtocolTextIsBoundedPerCallAndPerSession) {
  EXPECT_EQ(run("bws.protocol.log(string.rep('x', 16384))\n"), "");
  const std::string one = run("bws.protocol.log(string.rep('x', 16385))\n");
  EXPECT_NE(one.find(":1: bad argument #1 to 'bws.protocol.log' (text of 16385 bytes is longer than the 16384 allowed)"),
            std::string::npos)
      << one;
  const std::string many = run("for i = 1, 2000 do bws.capture.annotate(string.rep('n', 16000)) end\n");
  EXPECT_NE(many.find(":1: bws.capture.annotate: the protocol's text (marks, notes, phases, log lines) passed 16 MiB "
                      "in this session; a protocol logs its plan, not a stream"),
            std::string::npos)
      << many;
}

}  // namespace
}  // namespace bws::test
