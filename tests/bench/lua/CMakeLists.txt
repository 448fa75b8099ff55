# Lua engine: cost of a binding call and of a cycle callback (figures, not tests).
add_executable(bench_lua bench_lua.cpp)
target_include_directories(bench_lua PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_lua PRIVATE bws_lua_engine bws_control benchmark::benchmark)
