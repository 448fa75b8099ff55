#include "lua/sandbox.hpp"
#include "core/input_file.hpp"
#include "lua/budgeted_library.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include <lua.hpp>

#include "core/error.hpp"
#include "core/text.hpp"

// A note on errors: Lua (a C library here) raises errors with longjmp, which
// skips C++ destructors. Code that can raise therefore keeps no owning C++
// objects alive in the frames between the raising call and the protected call
// that catches it: strings are pushed onto the Lua stack first, and C++ work
// that can throw runs in an inner scope that ends before lua_error.

namespace bws::lua {

namespace {

constexpr int kHookEvery = 1000;  // instructions between budget checks

// Returned by getmetatable("") instead of the real string metatable.
constexpr bool kStringMetatableValue = false;

const char* const kBaseAllowlist[] = {
    "assert", "error",  "getmetatable", "ipairs",   "next",     "pairs",    "pcall",  "rawequal",
    "rawget", "rawlen", "rawset",       "select",   "setmetatable", "tonumber", "tostring", "type",
    "xpcall", "_VERSION"};

struct LibCopy {
  const char* name;
  const char* removed[3];  // fields left out of the environment's copy
};
const LibCopy kLibraries[] = {
    {"string", {"dump", nullptr, nullptr}},
    {"table", {nullptr, nullptr, nullptr}},
    {"math", {"randomseed", nullptr, nullptr}},  // seeded once from the session seed
    {"utf8", {nullptr, nullptr, nullptr}},
    {"coroutine", {nullptr, nullptr, nullptr}},
};

const char kModulesKey[] = "bws.sandbox.modules";  // registry: require cache
const char kLoadingKey[] = "bws.sandbox.loading";  // registry: sentinel for a module being loaded

}  // namespace

struct LuaSandbox::Impl {
  LuaSandbox* owner = nullptr;
  std::size_t used = 0;
  std::size_t limit = 0;
  bool cap_hit = false;
  std::uint64_t budget = 0;
  std::uint64_t count = 0;
  bool killed = false;
  int bindings_reserving = 0;  // BindingAllocation objects alive
  // Why a killed script was stopped: every later hook raises the same error.
  enum class Stop { Budget, LibraryBudget, CpuTime } stop = Stop::Budget;
  std::int64_t cpu_limit_ns = 0;
  std::int64_t started_cpu_ns = 0;  // this thread's CPU time at reset_budget()
  std::int64_t last_probe_ns = 0;   // CLOCK_MONOTONIC_COARSE when the CPU time was last read
  std::function<void(lua_State*)> extension;
};

namespace {

using Impl = LuaSandbox::Impl;

Impl* impl_of(lua_State* L) { return *static_cast<Impl**>(lua_getextraspace(L)); }

void* capped_alloc(void* ud, void* ptr, std::size_t osize, std::size_t nsize) {
  auto* m = static_cast<Impl*>(ud);
  const std::size_t old = ptr != nullptr ? osize : 0;  // osize is a type tag when ptr is null
  if (nsize == 0) {
    std::free(ptr);
    m->used -= old;
    return nullptr;
  }
  // A binding building its result may pass the cap by the reserve, so `used`
  // can be above `limit`: compare without unsigned wrap-around.
  const std::size_t cap = m->limit + (m->bindings_reserving > 0 ? BindingAllocation::kBindingReserveBytes : 0);
  if (nsize > old && (m->used >= cap || nsize - old > cap - m->used)) {
    m->cap_hit = true;  // Lua turns the null into "not enough memory"
    return nullptr;
  }
  void* p = std::realloc(ptr, nsize);
  if (p == nullptr) return nullptr;
  m->used = m->used - old + nsize;
  return p;
}

// Writes "src:line: " of the innermost Lua frame of L into buf ("" if none).
void innermost_where(lua_State* L, int first_level, char* buf, std::size_t size) {
  buf[0] = '\0';
  lua_Debug ar;
  for (int level = first_level; lua_getstack(L, level, &ar) != 0; ++level) {
    if (lua_getinfo(L, "Sl", &ar) != 0 && ar.currentline > 0) {
      std::snprintf(buf, size, "%s:%d: ", ar.short_src, ar.currentline);
      return;
    }
  }
}

void count_hook(lua_State* L, lua_Debug* ar);

std::int64_t now_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

// The CPU-time backstop. CPU time, not wall time: a session paused (Ctrl-Z,
// a debugger) or a script thread waiting for the session gate has done no
// work. Reading the thread's CPU clock is a system call, so it is read at
// most every kProbeEveryNs of wall time (the coarse clock is a few ns, no
// call); the limit is then met within that of the truth.
constexpr std::int64_t kProbeEveryNs = 50'000'000;
void stop_script_if_cpu_time_is_up(lua_State* L, Impl* m);

// Stops the script: raises its error, and from then on the hook checks every
// instruction and raises it again, so a script that catches the error with
// pcall cannot keep running: the error reaches the top.
[[noreturn]] void stop_script(lua_State* L, Impl* m, Impl::Stop why) {
  m->killed = true;
  m->stop = why;
  lua_sethook(L, count_hook, LUA_MASKCOUNT, 1);
  char where[256];
  innermost_where(L, 0, where, sizeof where);
  switch (why) {
    case Impl::Stop::Budget:
      lua_pushfstring(L, "%sinstruction budget of %I exceeded", where, static_cast<lua_Integer>(m->budget));
      break;
    case Impl::Stop::LibraryBudget:
      lua_pushfstring(L,
                      "%sinstruction budget of %I exceeded (string pattern matching and "
                      "table.insert/remove/move/sort count toward it)",
                      where, static_cast<lua_Integer>(m->budget));
      break;
    case Impl::Stop::CpuTime:
      lua_pushfstring(L,
                      "%sthe script used more than %f s of CPU time in one step (library work on large "
                      "data, which the instruction budget does not see) and was stopped",
                      where, static_cast<lua_Number>(m->cpu_limit_ns) * 1e-9);
      break;
  }
  lua_error(L);
  std::abort();  // lua_error does not return
}

void count_hook(lua_State* L, lua_Debug* /*ar*/) {
  Impl* m = impl_of(L);
  if (m->killed) stop_script(L, m, m->stop);
  m->count += kHookEvery;
  if (m->count > m->budget) stop_script(L, m, Impl::Stop::Budget);
  // Instructions that each do a lot of C work on big strings (comparing,
  // repeating, concatenating megabytes) count as one: CPU time is their bound.
  stop_script_if_cpu_time_is_up(L, m);
}

void stop_script_if_cpu_time_is_up(lua_State* L, Impl* m) {
  const std::int64_t now = now_ns(CLOCK_MONOTONIC_COARSE);
  if (now - m->last_probe_ns < kProbeEveryNs) return;
  m->last_probe_ns = now;
  if (now_ns(CLOCK_THREAD_CPUTIME_ID) - m->started_cpu_ns > m->cpu_limit_ns) stop_script(L, m, Impl::Stop::CpuTime);
}

}  // namespace

// Library work the hook cannot see (budgeted_library.c): pattern steps and
// table loops count as instructions.
extern "C" void bws_lua_charge(lua_State* L, lua_Unsigned steps) {
  Impl* m = impl_of(L);
  if (m->killed) stop_script(L, m, m->stop);
  if (steps <= m->budget - std::min(m->count, m->budget)) {
    m->count += steps;
    // Inside one call the hook never runs: the CPU-time backstop is here too
    // (with a budget raised far enough, a pattern can take that long).
    stop_script_if_cpu_time_is_up(L, m);
    return;
  }
  m->count = m->budget + 1;
  stop_script(L, m, Impl::Stop::LibraryBudget);
}

namespace {

bool valid_module_name(const char* s) {
  // ^[a-z_][a-z0-9_]*(\.[a-z_][a-z0-9_]*)*$
  bool segment_start = true;
  std::size_t n = 0;
  for (; *s != '\0'; ++s, ++n) {
    const char c = *s;
    const bool lower = (c >= 'a' && c <= 'z') || c == '_';
    const bool digit = c >= '0' && c <= '9';
    if (segment_start) {
      if (!lower) return false;
      segment_start = false;
    } else if (c == '.') {
      segment_start = true;
    } else if (!lower && !digit) {
      return false;
    }
  }
  return n > 0 && n <= 200 && !segment_start;
}

// Returns an error message, or "" with path/bytes filled in.
std::string resolve_module(const Impl& m, const std::string& name, std::string* path, std::string* bytes) {
  namespace fs = std::filesystem;
  std::string rel = name;
  for (char& c : rel)
    if (c == '.') c = '/';
  *path = m.owner->options().lib_dir + "/" + rel + ".lua";
  std::error_code ec;
  if (!fs::is_regular_file(*path, ec))
    return "require: module '" + name + "' not found (no file " + *path + ")";
  // A symlink inside the lib dir must not lead out of it.
  const std::string root = fs::weakly_canonical(m.owner->options().lib_dir, ec).string() + "/";
  const std::string real = fs::weakly_canonical(*path, ec).string();
  if (ec || real.compare(0, root.size(), root) != 0)
    return "require: module '" + name + "' resolves outside the lib dir " + m.owner->options().lib_dir;
  try {
    *bytes = LuaSandbox::read_file(*path);
    if (m.owner->options().verifier) m.owner->options().verifier(name, *path, *bytes);
  } catch (const std::exception& e) {
    return "require: module '" + name + "' refused: " + e.what();
  }
  return "";
}

int l_require(lua_State* L) {
  Impl* m = impl_of(L);
  const char* name = luaL_checkstring(L, 1);
  if (!valid_module_name(name))
    return luaL_error(L,
                      "require: bad module name '%s' (expected lowercase names like 'schedule' or "
                      "'gait.phases'; only modules in the lib dir are reachable)",
                      name);
  lua_getfield(L, LUA_REGISTRYINDEX, kModulesKey);
  const int cache = lua_gettop(L);
  lua_getfield(L, cache, name);
  if (!lua_isnil(L, -1)) {
    lua_getfield(L, LUA_REGISTRYINDEX, kLoadingKey);
    if (lua_rawequal(L, -1, -2) != 0) return luaL_error(L, "require: module '%s' requires itself (cycle)", name);
    lua_pop(L, 1);
    return 1;
  }
  lua_pop(L, 1);
  bool ok = false;
  {
    std::string path, bytes;
    const std::string err = resolve_module(*m, name, &path, &bytes);
    ok = err.empty();
    if (ok) {
      lua_pushlstring(L, path.data(), path.size());
      lua_pushlstring(L, bytes.data(), bytes.size());
    } else {
      lua_pushlstring(L, err.data(), err.size());
    }
  }
  if (!ok) {
    luaL_where(L, 1);
    lua_insert(L, -2);
    lua_concat(L, 2);
    return lua_error(L);
  }
  const int path_i = lua_gettop(L) - 1, bytes_i = lua_gettop(L);
  lua_getfield(L, LUA_REGISTRYINDEX, kLoadingKey);
  lua_setfield(L, cache, name);
  m->owner->push_environment(L);
  std::size_t len = 0;
  const char* data = lua_tolstring(L, bytes_i, &len);
  m->owner->load_chunk(L, data, len, lua_tostring(L, path_i));
  lua_pushstring(L, name);
  if (lua_pcall(L, 1, 1, 0) != LUA_OK) {
    lua_pushnil(L);
    lua_setfield(L, cache, name);  // a later require may try again
    return lua_error(L);
  }
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    lua_pushboolean(L, 1);
  }
  lua_pushvalue(L, -1);
  lua_setfield(L, cache, name);
  return 1;
}

int l_print(lua_State* L) {
  Impl* m = impl_of(L);
  const int n = lua_gettop(L);
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  for (int i = 1; i <= n; ++i) {
    if (i > 1) luaL_addchar(&b, '\t');
    luaL_tolstring(L, i, nullptr);
    luaL_addvalue(&b);
  }
  luaL_pushresult(&b);
  std::size_t len = 0;
  const char* s = lua_tolstring(L, -1, &len);
  bool failed = false;
  if (m->owner->options().print) {
    try {
      m->owner->options().print(std::string(s, len));
    } catch (const std::exception&) {
      failed = true;  // the host's log refused; the script is not at fault
    }
  }
  if (failed) return luaL_error(L, "print: the host log failed");
  return 0;
}

// load(chunk [, chunkname [, mode [, env]]]): text chunks only, _ENV = the
// caller's environment (upvalue 1) unless an env is given.
int l_load(lua_State* L) {
  if (lua_type(L, 1) != LUA_TSTRING)
    return luaL_error(L, "bad argument #1 to 'load' (string expected, got %s; only text chunks are allowed)",
                      luaL_typename(L, 1));
  std::size_t len = 0;
  const char* s = lua_tolstring(L, 1, &len);
  const char* chunkname = luaL_optstring(L, 2, "=(load)");
  const bool has_env = !lua_isnone(L, 4);
  if (luaL_loadbufferx(L, s, len, chunkname, "t") != LUA_OK) {
    lua_pushnil(L);
    lua_insert(L, -2);
    return 2;
  }
  lua_pushvalue(L, has_env ? 4 : lua_upvalueindex(1));
  lua_setupvalue(L, -2, 1);
  return 1;
}

int l_collectgarbage(lua_State* L) {
  const char* opt = luaL_optstring(L, 1, "collect");
  if (std::strcmp(opt, "count") != 0)
    return luaL_error(L, "collectgarbage: option '%s' is not allowed in the sandbox (only \"count\")", opt);
  lua_pushnumber(L, static_cast<lua_Number>(lua_gc(L, LUA_GCCOUNT, 0)) +
                        static_cast<lua_Number>(lua_gc(L, LUA_GCCOUNTB, 0)) / 1024.0);
  return 1;
}

// setmetatable without finalizers. Lua runs a __gc metamethod with its debug
// hooks off, so the instruction budget never sees it: `while true do end` in
// one hung a batch check and, run by lua_close, the end of every session. A
// table is marked for finalization only if its metatable has __gc when it is
// set (Lua 5.4 manual, 2.5.3), and the check Lua makes is a raw one, so a raw
// look here is exact. The rest is lbaselib.c's luaB_setmetatable, written out
// so that its errors carry the script's line (a C wrapper calling the real
// one would report them at the wrapper).
int l_setmetatable(lua_State* L) {
  const int t = lua_type(L, 2);
  luaL_checktype(L, 1, LUA_TTABLE);
  luaL_argexpected(L, t == LUA_TNIL || t == LUA_TTABLE, 2, "nil or table");
  if (t == LUA_TTABLE) {
    lua_pushliteral(L, "__gc");
    const bool finalizer = lua_rawget(L, 2) != LUA_TNIL;
    lua_pop(L, 1);
    if (finalizer)
      return luaL_error(L, "setmetatable: a metatable with __gc is not allowed in a protocol (finalizers run "
                           "outside the instruction budget)");
  }
  if (luaL_getmetafield(L, 1, "__metatable") != LUA_TNIL) return luaL_error(L, "cannot change a protected metatable");
  lua_settop(L, 2);
  lua_setmetatable(L, 1);
  return 1;
}

// Adds to the table at -1 a shallow copy of the library table at `src`.
void copy_table(lua_State* L, int src, const char* const* removed, int n_removed) {
  src = lua_absindex(L, src);
  lua_newtable(L);
  lua_pushnil(L);
  while (lua_next(L, src) != 0) {
    bool skip = false;
    if (lua_type(L, -2) == LUA_TSTRING)
      for (int i = 0; i < n_removed; ++i)
        if (removed[i] != nullptr && std::strcmp(lua_tostring(L, -2), removed[i]) == 0) skip = true;
    if (skip) {
      lua_pop(L, 1);
      continue;
    }
    lua_pushvalue(L, -2);
    lua_insert(L, -2);
    lua_rawset(L, -4);
  }
}

int msg_handler(lua_State* L) {
  if (lua_type(L, 1) != LUA_TSTRING) return 1;
  char where[256];
  innermost_where(L, 1, where, sizeof where);
  std::size_t len = 0;
  const char* s = lua_tolstring(L, 1, &len);
  // Keep messages that already carry a position. Measured by length, not up
  // to a NUL: error("a\0b") keeps its whole text.
  const std::string_view text(s, len);
  const std::size_t nl = text.find('\n');
  bool positioned = false;
  for (std::size_t colon = text.find(':'); colon != std::string_view::npos && colon < nl;
       colon = text.find(':', colon + 1)) {
    std::size_t p = colon + 1;
    while (p < text.size() && text[p] >= '0' && text[p] <= '9') ++p;
    if (p > colon + 1 && p < text.size() && text[p] == ':') positioned = true;
  }
  if (!positioned && where[0] != '\0') {
    lua_pushstring(L, where);
    lua_pushvalue(L, 1);
    lua_concat(L, 2);
  }
  return 1;
}

struct ProtectCall {
  const std::function<void(lua_State*)>* body;
};

int protect_trampoline(lua_State* L) {
  auto* call = static_cast<ProtectCall*>(lua_touserdata(L, 1));
  lua_settop(L, 0);
  (*call->body)(L);
  return 0;
}

}  // namespace

std::string default_lib_dir() { return BWS_LUA_DEFAULT_LIB_DIR; }

LuaSandbox::LuaSandbox(SandboxOptions options) : options_(std::move(options)), impl_(std::make_unique<Impl>()) {
  impl_->owner = this;
  impl_->limit = options_.memory_limit_bytes;
  impl_->budget = options_.instruction_budget;
  impl_->cpu_limit_ns = static_cast<std::int64_t>(options_.cpu_time_limit_s * 1e9);
  L_ = lua_newstate(capped_alloc, impl_.get());
  if (L_ == nullptr)
    throw Error("lua sandbox: cannot create a Lua state within the memory cap of " +
                std::to_string(options_.memory_limit_bytes) + " bytes");
  *static_cast<Impl**>(lua_getextraspace(L_)) = impl_.get();
  lua_sethook(L_, count_hook, LUA_MASKCOUNT, kHookEvery);
  const std::string err = protect([this](lua_State* L) { build_base_library(); (void)L; });
  if (!err.empty()) {
    lua_close(L_);
    L_ = nullptr;
    throw Error("lua sandbox: setup failed: " + err);
  }
}

LuaSandbox::~LuaSandbox() {
  if (L_ != nullptr) lua_close(L_);
}

void LuaSandbox::build_base_library() {
  lua_State* L = L_;
  // Only the allowlisted libraries exist in this state at all.
  luaL_requiref(L, LUA_GNAME, luaopen_base, 1);
  luaL_requiref(L, LUA_STRLIBNAME, luaopen_string, 1);
  luaL_requiref(L, LUA_TABLIBNAME, luaopen_table, 1);
  luaL_requiref(L, LUA_MATHLIBNAME, luaopen_math, 1);
  luaL_requiref(L, LUA_UTF8LIBNAME, luaopen_utf8, 1);
  luaL_requiref(L, LUA_COLIBNAME, luaopen_coroutine, 1);
  lua_settop(L, 0);

  // Library loops in C are charged to the instruction budget (the hook never
  // fires inside them): a backtracking pattern or a table.move over 1e12
  // elements ends like an endless loop, not as a hung session.
  lua_getglobal(L, "string");
  lua_getglobal(L, "table");
  bws_lua_install_budgeted_library(L, -2, -1);
  lua_settop(L, 0);

  // Deterministic random numbers: seeded from the session seed, once.
  lua_getglobal(L, "math");
  lua_getfield(L, -1, "randomseed");
  lua_pushinteger(L, static_cast<lua_Integer>(options_.seed));
  lua_call(L, 1, 0);
  lua_settop(L, 0);

  // The string metatable: methods come from a private copy without dump, and
  // getmetatable("") answers false, so scripts can neither reach nor change it.
  lua_pushliteral(L, "");
  lua_getmetatable(L, -1);
  lua_getglobal(L, "string");
  const char* removed[] = {"dump"};
  copy_table(L, -1, removed, 1);
  lua_setfield(L, -3, "__index");
  lua_pop(L, 1);
  lua_pushboolean(L, kStringMetatableValue);
  lua_setfield(L, -2, "__metatable");
  lua_settop(L, 0);

  lua_newtable(L);
  lua_setfield(L, LUA_REGISTRYINDEX, kModulesKey);
  lua_newtable(L);  // a unique value no module can return
  lua_setfield(L, LUA_REGISTRYINDEX, kLoadingKey);
}

void LuaSandbox::set_environment_extension(std::function<void(lua_State*)> extension) {
  impl_->extension = std::move(extension);
}

void LuaSandbox::push_environment(lua_State* L) {
  lua_createtable(L, 0, 40);
  const int env = lua_gettop(L);
  lua_rawgeti(L, LUA_REGISTRYINDEX, LUA_RIDX_GLOBALS);
  const int globals = lua_gettop(L);
  for (const char* name : kBaseAllowlist) {
    lua_getfield(L, globals, name);
    lua_setfield(L, env, name);
  }
  for (const LibCopy& lib : kLibraries) {
    lua_getfield(L, globals, lib.name);
    copy_table(L, -1, lib.removed, 3);
    lua_setfield(L, env, lib.name);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);  // globals
  lua_pushcfunction(L, l_print);
  lua_setfield(L, env, "print");
  lua_pushcfunction(L, l_require);
  lua_setfield(L, env, "require");
  lua_pushcfunction(L, l_collectgarbage);
  lua_setfield(L, env, "collectgarbage");
  lua_pushcfunction(L, l_setmetatable);
  lua_setfield(L, env, "setmetatable");
  lua_pushvalue(L, env);
  lua_pushcclosure(L, l_load, 1);
  lua_setfield(L, env, "load");
  lua_pushvalue(L, env);
  lua_setfield(L, env, "_G");
  if (impl_->extension) impl_->extension(L);
  lua_settop(L, env);
}

void LuaSandbox::load_chunk(lua_State* L, const char* bytes, std::size_t size, const char* name) {
  // A UTF-8 byte-order mark before the text (a Windows editor's) is skipped,
  // as the stand-alone `lua` does (luaL_loadfilex); lines count as before.
  if (std::string_view(bytes, size).substr(0, kUtf8Bom.size()) == kUtf8Bom) {
    bytes += kUtf8Bom.size();
    size -= kUtf8Bom.size();
  }
  // UTF-16 shows in the first two bytes: its byte-order mark, or a NUL
  // beside an ASCII character (no Lua text starts with a NUL).
  // lua_error longjmps: no std::string may be alive when it is called.
  bool utf16 = false;
  {
    const std::string why = utf16_refusal(std::string_view(bytes, std::min<std::size_t>(size, 2)));
    if (!why.empty()) lua_pushfstring(L, "%s: %s", name, why.c_str());
    utf16 = !why.empty();
  }
  if (utf16) lua_error(L);
  if (size >= 4 && std::memcmp(bytes, LUA_SIGNATURE, 4) == 0) {
    lua_pushfstring(L, "%s: precompiled bytecode is refused (scripts are loaded as text only)", name);
    lua_error(L);
  }
  lua_pushfstring(L, "@%s", name);
  const int status = luaL_loadbufferx(L, bytes, size, lua_tostring(L, -1), "t");
  lua_remove(L, -2);  // the chunk name
  if (status != LUA_OK) {
    // The parser's own errors carry "name:line:"; a limit it hits in C
    // ("C stack overflow" from nesting 200 levels deep) carries nothing.
    const char* msg = lua_tostring(L, -1);
    const std::size_t n = std::strlen(name);
    if (msg != nullptr && !(std::strncmp(msg, name, n) == 0 && msg[n] == ':')) {
      lua_pushfstring(L, "%s: %s (nesting too deep to parse)", name, msg);
      lua_remove(L, -2);
    }
    lua_error(L);
  }
  lua_pushvalue(L, -2);
  lua_setupvalue(L, -2, 1);  // _ENV
  lua_remove(L, -2);         // the environment
}

std::string LuaSandbox::read_file(const std::string& path) {
  require_regular_file(path, path + ": script file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open script file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(path + ": cannot read script file");
  return ss.str();
}

std::string LuaSandbox::protect(const std::function<void(lua_State*)>& body) {
  reset_budget();
  lua_State* L = L_;
  const int base = lua_gettop(L);
  ProtectCall call{&body};
  lua_pushcfunction(L, msg_handler);
  lua_pushcfunction(L, protect_trampoline);
  lua_pushlightuserdata(L, &call);
  const int status = lua_pcall(L, 1, 0, base + 1);
  std::string err;
  if (status != LUA_OK) err = format_error(L, status, "");
  lua_settop(L, base);
  return err;
}

int LuaSandbox::resume(lua_State* co, int nargs, int* nresults, std::string* error) {
  reset_budget();
  lua_sethook(co, count_hook, LUA_MASKCOUNT, kHookEvery);
  int nres = 0;
  const int status = lua_resume(co, L_, nargs, &nres);
  if (nresults != nullptr) *nresults = nres;
  if (status != LUA_OK && status != LUA_YIELD && error != nullptr) *error = format_error(co, status, "");
  return status;
}

BindingAllocation::BindingAllocation(lua_State* L) : L_(L) { ++impl_of(L_)->bindings_reserving; }
BindingAllocation::~BindingAllocation() {
  Impl* m = impl_of(L_);
  if (m->bindings_reserving > 0) --m->bindings_reserving;
}

void LuaSandbox::reset_budget() {
  impl_->count = 0;
  impl_->killed = false;
  impl_->bindings_reserving = 0;
  impl_->started_cpu_ns = now_ns(CLOCK_THREAD_CPUTIME_ID);
  impl_->last_probe_ns = now_ns(CLOCK_MONOTONIC_COARSE);
  if (L_ != nullptr) lua_sethook(L_, count_hook, LUA_MASKCOUNT, kHookEvery);
}

std::uint64_t LuaSandbox::instructions_used() const { return impl_->count; }
std::size_t LuaSandbox::memory_used() const { return impl_->used; }

std::string LuaSandbox::format_error(lua_State* thread, int status, const std::string& fallback_where) {
  std::string msg;
  const int t = lua_type(thread, -1);
  if (t == LUA_TSTRING || t == LUA_TNUMBER) {
    std::size_t len = 0;
    const char* s = lua_tolstring(thread, -1, &len);
    msg.assign(s, len);  // all of it: an error text may hold a NUL
  } else {
    msg = std::string("(error object is a ") + lua_typename(thread, t) + " value)";
  }
  const bool memory = status == LUA_ERRMEM || msg == "not enough memory";
  if (memory) msg = "memory cap of " + std::to_string(options_.memory_limit_bytes) + " bytes exceeded";
  // A position "name:digits:" in the first line?
  bool positioned = false;
  const std::size_t eol = msg.find('\n');
  for (std::size_t c = msg.find(':'); c != std::string::npos && c < eol; c = msg.find(':', c + 1)) {
    std::size_t p = c + 1;
    while (p < msg.size() && std::isdigit(static_cast<unsigned char>(msg[p])) != 0) ++p;
    if (p > c + 1 && p < msg.size() && msg[p] == ':') positioned = true;
  }
  if (!positioned) {
    char where[256];
    innermost_where(thread, 0, where, sizeof where);  // a failed coroutine keeps its stack
    if (where[0] != '\0') {
      msg = where + msg;
    } else if (!fallback_where.empty()) {
      msg = fallback_where + ": " + msg;
    }
  }
  return msg;
}

}  // namespace bws::lua
