# End-to-end tests that run the real `bws` program as a user would.
foreach(t test_cli test_estimation_cli)
  bws_add_test(${t} SOURCES ${t}.cpp LIBS bws_core)
  target_compile_definitions(${t} PRIVATE BWS_BINARY="$<TARGET_FILE:bws>")
  add_dependencies(${t} bws)
endforeach()
