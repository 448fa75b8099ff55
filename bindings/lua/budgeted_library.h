#pragma once
/* The sandbox's work budget for library functions that loop in C
** (budgeted_library.c): string patterns, plain find, and the table
** functions whose loops are as long as the script asks. */
#include <lua.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Implemented by the sandbox (sandbox.cpp): adds `steps` to the script's
** instruction count and raises "instruction budget of N exceeded" (naming
** the script line) once the count is past the budget. */
void bws_lua_charge(lua_State *L, lua_Unsigned steps);

/* Replaces string.find, match, gmatch and gsub in the table at string_lib by
** the budgeted matcher, and wraps table.insert, remove, move and sort in the
** table at table_lib so that each is charged its length first. Call before
** the string metatable's __index is made from string_lib. */
void bws_lua_install_budgeted_library(lua_State *L, int string_lib, int table_lib);

#ifdef __cplusplus
}
#endif
