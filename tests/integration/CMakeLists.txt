# End-to-end tests that run the real `bws` program as a user would.
foreach(t test_cli test_estimation_cli test_lift_cli test_run_cli test_sessions_cli test_replay_cli)
  bws_add_test(${t} SOURCES ${t}.cpp LIBS bws_core)
  target_compile_definitions(${t} PRIVATE BWS_BINARY="$<TARGET_FILE:bws>")
  add_dependencies(${t} bws)
endforeach()
# The gaittoolbox trial of its dataset test is written from the walker.
target_link_libraries(test_estimation_cli PRIVATE bws_subject)
# A real-time session whose assertions are about the script thread: alone.
bws_add_test(test_run_realtime_cli SERIAL SOURCES test_run_realtime_cli.cpp LIBS bws_core)
target_compile_definitions(test_run_realtime_cli PRIVATE BWS_BINARY="$<TARGET_FILE:bws>")
add_dependencies(test_run_realtime_cli bws)
# `bws run --hw` against `bws sim-rig`: two real-time processes on the UDP bridge, alone.
bws_add_test(test_run_hw_cli SERIAL SOURCES test_run_hw_cli.cpp LIBS bws_core)
target_compile_definitions(test_run_hw_cli PRIVATE BWS_BINARY="$<TARGET_FILE:bws>")
add_dependencies(test_run_hw_cli bws)

# Inbound LCM never commands the lift: the same seeded session is byte-identical
# with and without a flood of every message type on its live udpm bus.
add_test(NAME integration.inbound_lcm_ignored
  COMMAND ${BWS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/inbound_lcm_ignored.py
          $<TARGET_FILE:bws> $<TARGET_FILE:bws_publish_pattern> ${BWS_LCM_LOGGER} ${CMAKE_CURRENT_BINARY_DIR}/inbound)
set_tests_properties(integration.inbound_lcm_ignored PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/tools/python:${BWS_PYTHON_DIR}:${PROJECT_SOURCE_DIR}/tests/support;PYTHONDONTWRITEBYTECODE=1"
  SKIP_RETURN_CODE 77 TIMEOUT 300)

# Session logs and Debian's lcm-logplayer / lcm-logger (liblcm-bin) both ways,
# on udpm inside a private network namespace (skips with 77 where that is not allowed).
find_program(BWS_LCM_LOGPLAYER lcm-logplayer)
if(NOT BWS_LCM_LOGPLAYER)
  set(BWS_LCM_LOGPLAYER "lcm-logplayer-not-found")  # the test then skips, naming liblcm-bin
endif()
add_test(NAME integration.lcm_interop
  COMMAND ${BWS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/lcm_interop.py
          $<TARGET_FILE:bws> ${BWS_LCM_LOGGER} ${BWS_LCM_LOGPLAYER} ${CMAKE_CURRENT_BINARY_DIR}/lcm_interop)
set_tests_properties(integration.lcm_interop PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/tests/support;PYTHONDONTWRITEBYTECODE=1"
  SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)  # a real-time session recorded over udpm: alone

# bws monitor against a live udpm session (private network namespace; skips with 77 where
# that is not allowed): what it shows, its exit codes, and that it is read-only.
add_test(NAME integration.monitor_live
  COMMAND ${BWS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/monitor_live.py
          $<TARGET_FILE:bws> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/monitor_live ${BWS_LCM_LOGPLAYER})
set_tests_properties(integration.monitor_live PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/tests/support;PYTHONDONTWRITEBYTECODE=1"
  SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)  # a real-time session watched over udpm: alone

# bws console against a live --realtime --console session: the socket's modes, busy,
# a piped command and its reply, the tmux prompt with completion and history (skipped
# without tmux), and the command in the session's BWS_CONSOLE / BWS_REQUEST.
add_test(NAME integration.console_live
  COMMAND ${BWS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/console_live.py
          $<TARGET_FILE:bws> ${CMAKE_CURRENT_BINARY_DIR}/console_live)
set_tests_properties(integration.console_live PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/tools/python:${BWS_PYTHON_DIR}:${PROJECT_SOURCE_DIR}/tests/support;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 300 RUN_SERIAL TRUE)  # a real-time session: alone
