# bindings tests: the Lua sandbox, the API table's three products, the runner.
add_library(bws_lua_lib_testing STATIC lua_lib_testing.cpp)
target_include_directories(bws_lua_lib_testing PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bws_lua_lib_testing PUBLIC bws_lua_engine)

bws_add_test(test_lua_bindings SOURCES test_lua_sandbox.cpp test_lua_budgeted_library.cpp test_lua_protocol.cpp test_lua_api.cpp
             test_lua_lib_testing.cpp LIBS bws_lua_engine bws_lua_lib_testing)

# The Lua library tests (scripts/lib/tests/*_test.lua), run in the engine's sandbox.
add_executable(bws_lua_test_runner lua_test_runner_main.cpp)
target_link_libraries(bws_lua_test_runner PRIVATE bws_lua_lib_testing)
if(EXISTS ${PROJECT_SOURCE_DIR}/scripts/lib/tests)
  add_test(NAME lua_lib_tests COMMAND bws_lua_test_runner ${PROJECT_SOURCE_DIR}/scripts/lib/tests)
endif()

# luacheck (Debian lua-check) on every script and protocol, as lua54.
find_program(BWS_LUACHECK luacheck REQUIRED)
add_test(NAME luacheck COMMAND ${BWS_LUACHECK} --no-color --codes scripts protocols
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
