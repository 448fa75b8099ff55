# End-to-end tests that run the real `bws` program as a user would.
bws_add_test(test_cli SOURCES test_cli.cpp LIBS bws_core)
target_compile_definitions(test_cli PRIVATE BWS_BINARY="$<TARGET_FILE:bws>")
add_dependencies(test_cli bws)
