# cmake -DBINARY=test_main_selfcheck -P check_test_main.cmake
# The binary's suite fails in SetUpTestSuite: the run must fail, say why, and
# print nothing that CTest's gtest skip rule ("[  SKIPPED ]") reads as a skip.
execute_process(COMMAND ${BINARY} OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(rc EQUAL 0)
  message(FATAL_ERROR "exit code 0 for a suite whose SetUpTestSuite failed:\n${out}${err}")
endif()
if(NOT out MATCHES "SetUpFails.NeverRuns cannot run: SetUpTestSuite of SetUpFails failed")
  message(FATAL_ERROR "no 'cannot run' line:\n${out}${err}")
endif()
if(out MATCHES "\\[  SKIPPED \\]")
  message(FATAL_ERROR "printed as skipped:\n${out}${err}")
endif()
