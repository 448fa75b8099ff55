# Lua engine: cost of a binding call and of a cycle callback (figures, not tests).
add_executable(bench_lua bench_lua.cpp)
target_include_directories(bench_lua PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_lua PRIVATE bws_lua_engine bws_control benchmark::benchmark)
# What a model swap costs the thread that holds the session gate.
target_link_libraries(bench_lua PRIVATE bws_protocol_session)
target_compile_definitions(bench_lua PRIVATE
  BWS_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/engine/estimation/models/default.bwsm")
