#include "bindings/lua_lib_testing.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <vector>

#include <lua.hpp>

#include "bindings/fake_host.hpp"
#include "lua/protocol_runner.hpp"

namespace bws::test {

namespace {

struct Tally {
  int checks = 0;
  std::vector<std::string> failures;
};

Tally& tally_of(lua_State* L) { return *static_cast<Tally*>(lua_touserdata(L, lua_upvalueindex(1))); }

// Records "where: text" (where = the test line that called expect_*).
void record_failure(lua_State* L, const char* text) {
  luaL_where(L, 1);
  const std::string where = lua_tostring(L, -1);
  lua_pop(L, 1);
  tally_of(L).failures.push_back(where + text);
}

bool deep_equal(lua_State* L, int a, int b, int depth) {
  a = lua_absindex(L, a);
  b = lua_absindex(L, b);
  if (lua_type(L, a) != LUA_TTABLE || lua_type(L, b) != LUA_TTABLE) return lua_rawequal(L, a, b) != 0;
  if (depth > 20) return false;
  for (int pass = 0; pass < 2; ++pass) {
    const int from = pass == 0 ? a : b, to = pass == 0 ? b : a;
    lua_pushnil(L);
    while (lua_next(L, from) != 0) {
      lua_pushvalue(L, -2);
      lua_rawget(L, to);
      const bool same = deep_equal(L, -1, -2, depth + 1);
      lua_pop(L, 2);
      if (!same) {
        lua_pop(L, 1);
        return false;
      }
    }
  }
  return true;
}

std::string describe(lua_State* L, int i) {
  if (lua_type(L, i) == LUA_TSTRING) return std::string("\"") + lua_tostring(L, i) + "\"";
  luaL_tolstring(L, i, nullptr);
  std::string s = lua_tostring(L, -1);
  lua_pop(L, 1);
  return s;
}

std::string what_suffix(lua_State* L, int i) {
  return lua_type(L, i) == LUA_TSTRING ? std::string(" (") + lua_tostring(L, i) + ")" : "";
}

int l_expect_eq(lua_State* L) {
  ++tally_of(L).checks;
  if (!deep_equal(L, 1, 2, 0)) {
    const std::string text =
        "expect_eq failed" + what_suffix(L, 3) + ": expected " + describe(L, 2) + ", got " + describe(L, 1);
    record_failure(L, text.c_str());
  }
  return 0;
}

int l_expect_near(lua_State* L) {
  ++tally_of(L).checks;
  const double a = luaL_checknumber(L, 1), e = luaL_checknumber(L, 2), tol = luaL_checknumber(L, 3);
  if (!(std::fabs(a - e) <= tol)) {
    char buf[256];
    std::snprintf(buf, sizeof buf, ": expected %.9g +- %.3g, got %.9g", e, tol, a);
    const std::string text = "expect_near failed" + what_suffix(L, 4) + buf;
    record_failure(L, text.c_str());
  }
  return 0;
}

int l_expect_error(lua_State* L) {
  ++tally_of(L).checks;
  luaL_checktype(L, 1, LUA_TFUNCTION);
  const char* want = luaL_checkstring(L, 2);
  lua_pushvalue(L, 1);
  if (lua_pcall(L, 0, 0, 0) == LUA_OK) {
    const std::string text = std::string("expect_error failed: no error (wanted one containing \"") + want + "\")";
    record_failure(L, text.c_str());
    return 0;
  }
  const std::string got = describe(L, -1);
  if (got.find(want) == std::string::npos) {
    const std::string text = "expect_error failed: wanted an error containing \"" + std::string(want) + "\", got " + got;
    record_failure(L, text.c_str());
  }
  return 0;
}

}  // namespace

LuaLibTestResult run_lua_lib_tests(const std::string& dir, const std::string& lib_dir, std::ostream& out) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.size() > 9 && name.compare(name.size() - 9, 9, "_test.lua") == 0)
      files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  LuaLibTestResult result;
  for (const std::string& file : files) {
    ++result.files;
    FakeHost host;
    lua::SandboxOptions options;
    options.lib_dir = lib_dir;
    lua::ProtocolRunner runner(host, options);
    Tally tally;
    runner.set_extra_globals([&tally](lua_State* L) {
      const std::pair<const char*, lua_CFunction> fns[] = {
          {"expect_eq", l_expect_eq}, {"expect_near", l_expect_near}, {"expect_error", l_expect_error}};
      for (const auto& [name, fn] : fns) {
        lua_pushlightuserdata(L, &tally);
        lua_pushcclosure(L, fn, 1);
        lua_setfield(L, -2, name);
      }
    });
    runner.start(file);
    // The simulated walk: 0.1 s steps, and every second a gait cycle of each
    // leg (the right one paretic, stance 58 % / 62 %, so symmetry is 6.7 %).
    for (int i = 0; i < 100000 && runner.status() == lua::ProtocolRunner::Status::Running; ++i) {
      runner.step(host.now);
      host.now += 0.1;
      if (i % 10 == 9) {
        for (const char* side : {"right", "left"}) {
          host.finish_cycle(side);
          lua::CycleEvent ev;
          ev.index = host.cycles[side] - 1;
          ev.side = side;
          ev.paretic = ev.side == "right";
          ev.end_s = host.now;
          ev.start_s = host.now - 1.0;
          ev.duration_s = 1.0;
          ev.stance_pct = ev.paretic ? 58.0 : 62.0;
          ev.swing_pct = 100.0 - ev.stance_pct;
          ev.hip_rom_deg = ev.paretic ? 30.0 + ev.index : 40.0;
          ev.knee_rom_deg = ev.paretic ? 35.0 : 60.0;
          ev.speed_mps = host.speed;
          ev.stance_symmetry_pct = ev.index == 0 && ev.paretic ? std::nan("") : 100.0 * 4.0 / 60.0;
          runner.deliver_cycle(ev);
        }
      }
    }
    std::vector<std::string> problems = tally.failures;
    if (runner.status() == lua::ProtocolRunner::Status::Error) problems.push_back(runner.error());
    if (runner.status() == lua::ProtocolRunner::Status::Running) problems.push_back(file + ": did not finish");
    if (tally.checks == 0 && problems.empty()) problems.push_back(file + ": no expectations");
    result.checks += tally.checks;
    result.failures += static_cast<int>(problems.size());
    if (!problems.empty()) ++result.failed_files;
    out << (problems.empty() ? "PASS " : "FAIL ") << file << " (" << tally.checks << " checks)\n";
    for (const std::string& p : problems) out << "  " << p << "\n";
  }
  out << result.files - result.failed_files << "/" << result.files << " test files passed, " << result.checks
      << " checks, " << result.failures << " failures\n";
  return result;
}

}  // namespace bws::test
