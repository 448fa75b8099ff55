#include "session/console/console_eval.hpp"

#include "core/error.hpp"
#include "lua/api.hpp"

#include <lua.hpp>

namespace bws::console {
namespace {

// The REPL, in Lua: compiling the line as an expression first, then as a
// statement, is how lua.c tells the two apart. Runs in its own environment with (env) as its
// argument; its own code is trusted, the chunks it compiles run in env.
const char kRepl[] = R"lua(
local env = ...
local load, type, tostring, pairs, ipairs = load, type, tostring, pairs, ipairs
local sort, concat, pack, min = table.sort, table.concat, table.pack, math.min
local math_type, format = math.type, string.format

local bws = env.bws
local function unavailable(name)
  return function()
    error(name .. " is not available in the console (a console command runs at once; waiting and " ..
          "callbacks are for protocols)", 2)
  end
end
for _, n in ipairs({"seconds", "cycles", "condition"}) do bws.wait[n] = unavailable("bws.wait." .. n) end
bws.on_cycle = unavailable("bws.on_cycle")
bws.on_safety = unavailable("bws.on_safety")

local function scalar(v)
  if type(v) == "string" then return format("%q", v) end
  if type(v) == "table" then return "{...}" end
  return tostring(v)
end

local function show(v)
  if type(v) ~= "table" then return tostring(v) end
  local n, parts = #v, {}
  for i = 1, min(n, 10) do parts[#parts + 1] = scalar(v[i]) end
  if n > 10 then parts[#parts + 1] = "... (" .. n .. " items)" end
  local keys = {}
  for k in pairs(v) do
    if not (math_type(k) == "integer" and k >= 1 and k <= n) then keys[#keys + 1] = k end
  end
  sort(keys, function(a, b) return tostring(a) < tostring(b) end)
  for _, k in ipairs(keys) do
    local name = (type(k) == "string" and k:match("^[%a_][%w_]*$")) and k or ("[" .. scalar(k) .. "]")
    parts[#parts + 1] = name .. " = " .. scalar(v[k])
  end
  return "{" .. concat(parts, ", ") .. "}"
end

-- An expression is compiled as an argument list of pack (a local of the
-- chunk, on line 1): evaluating it is then never a tail call, so an error in
-- `bws.f(x)` is reported at the console's line, not inside this REPL.
return function(chunk)
  local expr = chunk:sub(1, 1) == "=" and chunk:sub(2) or chunk
  local f = load("local __pack = ...; return __pack(" .. expr .. "\n)", "@console", "t", env)
  local r
  if f then
    r = f(pack)
  else
    local err
    f, err = load(chunk, "@console", "t", env)
    if not f then
      if err:sub(-5) == "<eof>" then return "more", "" end
      return "error", err
    end
    r = pack(f())
  end
  local out = {}
  for i = 1, r.n do out[i] = show(r[i]) end
  return "ok", concat(out, "\t")
end
)lua";

// Every error reads "console:LINE: message", also those Lua gives no position
// (a binary chunk, the memory cap).
std::string positioned(std::string msg) {
  if (msg.rfind("console:", 0) == 0) return msg;
  return "console:1: " + msg;
}

}  // namespace

ConsoleEvaluator::ConsoleEvaluator(lua::ScriptHost& host, lua::SandboxOptions options) {
  options.print = [this](const std::string& line) { printed_ += line + "\n"; };
  sandbox_ = std::make_unique<lua::LuaSandbox>(std::move(options));
  const std::string err = sandbox_->protect([&](lua_State* L) {
    sandbox_->push_environment(L);
    sandbox_->load_chunk(L, kRepl, sizeof kRepl - 1, "[bws console]");
    sandbox_->push_environment(L);  // the console's environment, kept by the REPL closure
    lua::push_api(L, &host);
    lua_setfield(L, -2, "bws");
    lua_call(L, 1, 1);
    eval_ref_ = luaL_ref(L, LUA_REGISTRYINDEX);
  });
  if (!err.empty()) throw Error("console: cannot set up the console environment: " + err);
}

ConsoleEvaluator::~ConsoleEvaluator() = default;

ConsoleEvaluator::Result ConsoleEvaluator::eval(const std::string& chunk) {
  printed_.clear();
  std::string status, text;
  const std::string err = sandbox_->protect([&](lua_State* L) {
    lua_rawgeti(L, LUA_REGISTRYINDEX, eval_ref_);
    lua_pushlstring(L, chunk.data(), chunk.size());
    lua_call(L, 1, 2);
    // Copied after the last call that can raise: nothing owning lives across a longjmp.
    status = lua_tostring(L, -2);
    std::size_t len = 0;
    const char* t = lua_tolstring(L, -1, &len);
    text.assign(t, len);  // a result may hold a NUL: kept, shown escaped
  });
  Result r;
  if (!err.empty()) {
    r.status = Result::Status::Error;
    r.text = printed_ + positioned(err);
  } else if (status == "more") {
    r.status = Result::Status::Incomplete;
  } else if (status == "error") {
    r.status = Result::Status::Error;
    r.text = printed_ + positioned(text);
  } else {
    r.text = printed_;
    if (!text.empty() || printed_.empty()) r.text += text;
    else r.text.pop_back();  // print() only: no trailing newline
  }
  return r;
}

}  // namespace bws::console
