# bindings/lua: the embedded Lua 5.4 protocol engine (DESIGN.md §7): sandbox,
# the one API description (bindings, LuaLS meta, reference doc) and the runner.
add_library(bws_lua_engine sandbox.cpp budgeted_library.c api_table.cpp api_render.cpp protocol_runner.cpp)
target_include_directories(bws_lua_engine PUBLIC ${PROJECT_SOURCE_DIR}/bindings)
target_link_libraries(bws_lua_engine PUBLIC bws_core bws_lua)
target_compile_definitions(bws_lua_engine PRIVATE BWS_LUA_DEFAULT_LIB_DIR="${PROJECT_SOURCE_DIR}/scripts/lib")

# bws_lua_gen --meta OUT --doc OUT: writes bws.meta.lua and docs/lua-api.md from the table.
add_executable(bws_lua_gen gen_main.cpp)
target_link_libraries(bws_lua_gen PRIVATE bws_lua_engine)
