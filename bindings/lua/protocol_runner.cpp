#include "lua/protocol_runner.hpp"

#include <lua.hpp>

#include <cstring>

#include "core/error.hpp"
#include "lua/api.hpp"

namespace bws::lua {

namespace {

// Waiting and callbacks, in Lua so that a wait yields from Lua code straight
// to the runner: no C function is ever on the coroutine's stack when it
// yields. Called with (api, token, step_now, on_protocol_coroutine); the
// token is a light userdata only the runner knows, so a stray
// coroutine.yield is told apart from a wait.
const char kPrelude[] = R"lua(
local api, token, step_now, on_protocol_coroutine = ...
local yield, type, error, tostring = coroutine.yield, type, error, tostring
local math_type, floor, huge = math.type, math.floor, math.huge
local cycles_completed = api.kinematics.cycles_completed
local cycle_handlers, safety_handlers = {}, {}
local in_callback = false

-- Level 3: the script line that called the bws function (4 from a helper of it).
local function bad(n, fname, msg, level)
  error(("bad argument #%d to '%s' (%s)"):format(n, fname, msg), level or 3)
end

-- A number as the C bindings' errors show it: NaN, not the C library's "-nan".
local function shown(x)
  if x ~= x then return "NaN" end
  return tostring(x)
end

local function not_in_callback(fname)
  if in_callback then
    error(("%s cannot be used in an on_cycle/on_safety callback (callbacks must return promptly)"):format(fname), 3)
  end
end

-- A wait yields to whoever resumed the coroutine it runs on. Inside a
-- coroutine of the script's own (coroutine.wrap(function() ... end)()) that
-- is the script itself, which went on at once: the wait, and the session
-- time the protocol meant to spend, silently vanished.
local function on_the_protocol(fname)
  if not on_protocol_coroutine() then
    error(("%s waits in the protocol's own flow: call it from the protocol, not from inside a coroutine"):format(fname), 3)
  end
end

local function check_side(side, fname)
  if side == nil then return "any" end
  if side ~= "right" and side ~= "left" and side ~= "any" then
    local got = type(side) ~= "string" and type(side)
      or #side > 40 and ("'%s...' (%d bytes)"):format(side:sub(1, 40), #side) or ("'" .. side .. "'")
    bad(2, fname, "expected 'right', 'left' or 'any', got " .. got, 4)
  end
  return side
end

local wait = {}

function wait.seconds(s)
  if math_type(s) == nil then bad(1, "bws.wait.seconds", "number expected, got " .. type(s)) end
  if s ~= s or s < 0 or s == huge then
    bad(1, "bws.wait.seconds", "finite number >= 0 expected, got " .. shown(s))
  end
  not_in_callback("bws.wait.seconds")
  on_the_protocol("bws.wait.seconds")
  local t_end = step_now() + s
  while step_now() < t_end do yield(token, t_end) end  -- the end: ProtocolRunner::wait()
end

function wait.cycles(n, side)
  if math_type(n) == nil then bad(1, "bws.wait.cycles", "number expected, got " .. type(n)) end
  if n ~= n or n < 0 or n == huge or n ~= floor(n) then
    bad(1, "bws.wait.cycles", "integer >= 0 expected, got " .. shown(n))
  end
  side = check_side(side, "bws.wait.cycles")
  not_in_callback("bws.wait.cycles")
  on_the_protocol("bws.wait.cycles")
  local target = cycles_completed(side) + n
  while cycles_completed(side) < target do yield(token, nil, target - cycles_completed(side), side) end
end

function wait.condition(predicate)
  if type(predicate) ~= "function" then
    bad(1, "bws.wait.condition", "function expected, got " .. type(predicate))
  end
  not_in_callback("bws.wait.condition")
  on_the_protocol("bws.wait.condition")
  while not predicate() do yield(token) end
end

local function on_cycle(callback)
  if type(callback) ~= "function" then bad(1, "bws.on_cycle", "function expected, got " .. type(callback)) end
  cycle_handlers[#cycle_handlers + 1] = callback
end

local function on_safety(callback)
  if type(callback) ~= "function" then bad(1, "bws.on_safety", "function expected, got " .. type(callback)) end
  safety_handlers[#safety_handlers + 1] = callback
end

local function dispatch_cycle(ev)
  in_callback = true
  for i = 1, #cycle_handlers do cycle_handlers[i](ev) end
  in_callback = false
end

local function dispatch_safety(state, cause)
  in_callback = true
  for i = 1, #safety_handlers do safety_handlers[i](state, cause) end
  in_callback = false
end

return { wait = wait, on_cycle = on_cycle, on_safety = on_safety }, dispatch_cycle, dispatch_safety
)lua";

const char kPreludeName[] = "[bws prelude]";

}  // namespace

const char* to_string(ProtocolRunner::Status s) {
  switch (s) {
    case ProtocolRunner::Status::NotStarted: return "not started";
    case ProtocolRunner::Status::Running: return "running";
    case ProtocolRunner::Status::Finished: return "finished";
    case ProtocolRunner::Status::Error: return "error";
  }
  return "?";
}

ProtocolRunner::ProtocolRunner(ScriptHost& host, SandboxOptions options) : host_(host) {
  options.seed = host.session().seed;
  if (!options.print) options.print = [this](const std::string& line) { host_.log(line); };
  sandbox_ = std::make_unique<LuaSandbox>(std::move(options));
  sandbox_->set_environment_extension([this](lua_State* L) { extend_environment(L); });
}

ProtocolRunner::~ProtocolRunner() = default;

void ProtocolRunner::set_extra_globals(std::function<void(lua_State*)> add) {
  if (status_ != Status::NotStarted) throw Error("ProtocolRunner::set_extra_globals: call it before start()");
  extra_globals_ = std::move(add);
}

int ProtocolRunner::step_now(lua_State* L) {
  const auto* self = static_cast<const ProtocolRunner*>(lua_touserdata(L, lua_upvalueindex(1)));
  lua_pushnumber(L, self->now_s_);
  return 1;
}

// Every environment made after the prelude gets its own `bws` table: fresh C
// closures plus the prelude's functions, so one script changing its `bws`
// cannot change another's (or a module's).
void ProtocolRunner::extend_environment(lua_State* L) {
  if (prelude_ref_ == LUA_NOREF) return;  // the prelude's own environment
  const int env = lua_gettop(L);
  push_api(L, &host_);
  const int bws = lua_gettop(L);
  lua_rawgeti(L, LUA_REGISTRYINDEX, prelude_ref_);
  const int prelude = lua_gettop(L);
  lua_getfield(L, bws, "wait");
  lua_getfield(L, prelude, "wait");
  lua_pushnil(L);
  while (lua_next(L, -2) != 0) {
    lua_pushvalue(L, -2);
    lua_insert(L, -2);
    lua_rawset(L, -5);
  }
  lua_pop(L, 2);
  lua_getfield(L, prelude, "on_cycle");
  lua_setfield(L, bws, "on_cycle");
  lua_getfield(L, prelude, "on_safety");
  lua_setfield(L, bws, "on_safety");
  lua_settop(L, bws);
  lua_setfield(L, env, "bws");
  if (extra_globals_) extra_globals_(L);
  lua_settop(L, env);
}

// True when the Lua code calling it runs on the protocol's own coroutine
// (a C function gets the calling coroutine's state).
int ProtocolRunner::on_protocol_coroutine(lua_State* L) {
  const auto* self = static_cast<const ProtocolRunner*>(lua_touserdata(L, lua_upvalueindex(1)));
  lua_pushboolean(L, L == self->main_);
  return 1;
}

ProtocolRunner::Status ProtocolRunner::start(const std::string& path) {
  if (status_ != Status::NotStarted) throw Error("ProtocolRunner::start: already started with " + path_);
  path_ = path;
  status_ = Status::Running;
  std::string bytes;
  try {
    bytes = LuaSandbox::read_file(path);
  } catch (const std::exception& e) {
    fail(e.what());
    return status_;
  }
  const std::string err = sandbox_->protect([&](lua_State* L) {
    // The prelude, in a plain sandbox environment.
    sandbox_->push_environment(L);
    sandbox_->load_chunk(L, kPrelude, sizeof kPrelude - 1, kPreludeName);
    push_api(L, &host_);
    lua_pushlightuserdata(L, this);
    lua_pushlightuserdata(L, this);
    lua_pushcclosure(L, step_now, 1);
    lua_pushlightuserdata(L, this);
    lua_pushcclosure(L, on_protocol_coroutine, 1);
    lua_call(L, 4, 3);
    dispatch_safety_ref_ = luaL_ref(L, LUA_REGISTRYINDEX);
    dispatch_cycle_ref_ = luaL_ref(L, LUA_REGISTRYINDEX);
    prelude_ref_ = luaL_ref(L, LUA_REGISTRYINDEX);
    // The protocol, as the body of its coroutine.
    sandbox_->push_environment(L);
    sandbox_->load_chunk(L, bytes.data(), bytes.size(), path.c_str());
    main_ = lua_newthread(L);
    lua_insert(L, -2);
    lua_xmove(L, main_, 1);
    main_ref_ = luaL_ref(L, LUA_REGISTRYINDEX);
    callback_ = lua_newthread(L);
    callback_ref_ = luaL_ref(L, LUA_REGISTRYINDEX);
  });
  if (!err.empty()) fail(err);
  return status_;
}

ProtocolRunner::Status ProtocolRunner::step(double now_s) {
  if (status_ == Status::NotStarted) throw Error("ProtocolRunner::step: start() a protocol first");
  if (status_ != Status::Running) return status_;
  now_s_ = now_s;
  int nres = 0;
  std::string err;
  const int rc = sandbox_->resume(main_, 0, &nres, &err);
  wait_ = Wait{};
  if (rc == LUA_OK) {
    lua_settop(main_, 0);
    status_ = Status::Finished;
  } else if (rc == LUA_YIELD) {
    // bws.wait.* yields the token; bws.wait.seconds then its end time,
    // bws.wait.cycles nil, the cycles still to come and the side.
    const bool waited = nres >= 1 && nres <= 4 && lua_touserdata(main_, -nres) == this;
    if (waited && nres >= 2 && lua_type(main_, -nres + 1) == LUA_TNUMBER) wait_.until_s = lua_tonumber(main_, -nres + 1);
    if (waited && nres == 4 && lua_type(main_, -2) == LUA_TNUMBER) {
      wait_.cycles = lua_tonumber(main_, -2);
      const char* side = lua_tostring(main_, -1);
      wait_.either_side = side != nullptr && std::strcmp(side, "any") == 0;
    }
    if (!waited) {
      lua_pushliteral(main_, "the protocol yielded outside bws.wait (use bws.wait.* to wait in a protocol)");
      fail(sandbox_->format_error(main_, LUA_ERRRUN, path_));
      return status_;
    }
    lua_pop(main_, nres);
  } else {
    fail(err);
  }
  return status_;
}

std::string ProtocolRunner::wait_site() const {
  if (status_ != Status::Running || main_ == nullptr || lua_status(main_) != LUA_YIELD) return "";
  std::string innermost;
  lua_Debug ar;
  for (int level = 0; lua_getstack(main_, level, &ar) != 0; ++level) {
    if (lua_getinfo(main_, "Sl", &ar) == 0 || ar.currentline <= 0) continue;
    const std::string src = ar.source[0] == '@' ? ar.source + 1 : ar.short_src;  // short_src cuts long paths
    if (src == kPreludeName) continue;
    const std::string site = src + ":" + std::to_string(ar.currentline);
    if (src == path_) return site;
    if (innermost.empty()) innermost = site;
  }
  return innermost;
}

int ProtocolRunner::cycle_trampoline(lua_State* L) {
  auto* self = static_cast<ProtocolRunner*>(lua_touserdata(L, 1));
  const auto* ev = static_cast<const CycleEvent*>(lua_touserdata(L, 2));
  lua_settop(L, 0);
  lua_rawgeti(L, LUA_REGISTRYINDEX, self->dispatch_cycle_ref_);
  push_cycle_event(L, *ev);
  lua_call(L, 1, 0);
  return 0;
}

int ProtocolRunner::safety_trampoline(lua_State* L) {
  auto* self = static_cast<ProtocolRunner*>(lua_touserdata(L, 1));
  const auto* sc = static_cast<const std::string* const*>(lua_touserdata(L, 2));
  lua_settop(L, 0);
  lua_rawgeti(L, LUA_REGISTRYINDEX, self->dispatch_safety_ref_);
  lua_pushlstring(L, sc[0]->data(), sc[0]->size());
  lua_pushlstring(L, sc[1]->data(), sc[1]->size());
  lua_call(L, 2, 0);
  return 0;
}

// Callbacks run on their own coroutine (reused while it ends cleanly) so a
// failure leaves its stack for the error's line, as for the main chunk.
void ProtocolRunner::run_callback(int (*trampoline)(lua_State*), const void* a, const void* b) {
  if (status_ != Status::Running) return;
  lua_settop(callback_, 0);
  lua_pushcfunction(callback_, trampoline);
  lua_pushlightuserdata(callback_, const_cast<void*>(a));
  lua_pushlightuserdata(callback_, const_cast<void*>(b));
  int nres = 0;
  std::string err;
  const int rc = sandbox_->resume(callback_, 2, &nres, &err);
  if (rc == LUA_OK) {
    lua_settop(callback_, 0);
  } else if (rc == LUA_YIELD) {
    fail(path_ + ": a callback yielded");  // unreachable: lua_call in the trampoline forbids it
  } else {
    fail(err);
  }
}

void ProtocolRunner::deliver_cycle(const CycleEvent& ev) { run_callback(cycle_trampoline, this, &ev); }

void ProtocolRunner::deliver_safety(const std::string& state, const std::string& cause) {
  const std::string* sc[2] = {&state, &cause};
  run_callback(safety_trampoline, this, sc);
}

void ProtocolRunner::fail(const std::string& message) {
  status_ = Status::Error;
  error_ = message;
}

}  // namespace bws::lua
