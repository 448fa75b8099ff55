bws_add_test(test_approval SOURCES test_approval.cpp test_lua_requires.cpp test_crypto.cpp LIBS bws_approval)

# `bws protocol` driven as a user drives it (exit codes 0/1/2/3, one-line messages).
bws_add_test(test_protocol_cli SOURCES test_protocol_cli.cpp LIBS bws_core)
target_include_directories(test_protocol_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration)
target_compile_definitions(test_protocol_cli PRIVATE BWS_BINARY="$<TARGET_FILE:bws>")
add_dependencies(test_protocol_cli bws)
