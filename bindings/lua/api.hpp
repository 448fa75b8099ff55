#pragma once
// The one description of the script API (DESIGN.md §7): every function under
// the global `bws`, with its parameters, returns and docs. From this table come
// the bindings (push_api), the LuaLS annotation file (render_meta) and the
// reference documentation (render_doc); tests/bindings checks all three agree.

#include <string>
#include <vector>

#include "lua/script_host.hpp"

struct lua_State;

namespace bws::lua {

using CFunction = int (*)(lua_State*);

struct ApiParam {
  const char* name;
  const char* type;  // LuaLS type: "number", "string", "integer", "fun(ev: bws.CycleEvent)", ...
  const char* unit;  // "" when unitless
  const char* doc;
  bool optional = false;
};

struct ApiReturn {
  const char* name;
  const char* type;
  const char* unit;
  const char* doc;
};

struct ApiFunction {
  const char* module;  // sub-table of bws ("lift" -> bws.lift); "" for bws itself
  const char* name;
  const char* doc;     // one line
  std::vector<ApiParam> params;
  std::vector<ApiReturn> returns;
  // The C implementation; nullptr for the functions the protocol runner's Lua
  // prelude defines (waiting and event callbacks must yield in Lua, never across C).
  CFunction impl;
  std::string full_name;  // "bws.lift.set_beta", filled in by api_functions()
};

struct ApiModule {
  const char* name;
  const char* doc;
};

// A table a function returns or a callback receives.
struct ApiType {
  const char* name;  // "bws.LiftStatus"
  const char* doc;
  std::vector<ApiParam> fields;  // optional = may be nil
};

const std::vector<ApiModule>& api_modules();
const std::vector<ApiFunction>& api_functions();
const std::vector<ApiType>& api_types();
const ApiType& api_type(const std::string& name);  // throws bws::Error for an unknown name

// [-0, +1] Pushes a new `bws` table holding every C function of the table,
// each bound to `host` (prelude entries are added by the protocol runner).
void push_api(lua_State* L, ScriptHost* host);

// [-0, +1] The table a cycle callback receives (fields: api_type("bws.CycleEvent")).
void push_cycle_event(lua_State* L, const CycleEvent& ev);

// The LuaLS "---@meta" file and the markdown reference, byte-stable.
std::string render_meta();
std::string render_doc();

}  // namespace bws::lua
