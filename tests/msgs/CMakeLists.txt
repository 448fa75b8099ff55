# msgs tests: generated types, channel table and CSV writers (C++); the Python
# log reader (unit tests, and against a log written by the real lcm-logger);
# the CSV generator's error messages.
bws_add_test(test_msgs SOURCES test_msgs.cpp LIBS bws_msgs bws_core)

set(py_path "PYTHONPATH=${PROJECT_SOURCE_DIR}/tools/python:${BWS_PYTHON_DIR}:${PROJECT_SOURCE_DIR}/tests/support")

add_test(NAME msgs.bwslog_unit
  COMMAND ${BWS_PYTHON3} -m unittest -v test_bwslog
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(msgs.bwslog_unit PROPERTIES ENVIRONMENT "${py_path};PYTHONDONTWRITEBYTECODE=1")

add_test(NAME msgs.lcm_csv_gen_errors
  COMMAND ${BWS_PYTHON3} -m unittest -v test_lcm_csv_gen
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(msgs.lcm_csv_gen_errors PROPERTIES
  ENVIRONMENT "BWS_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")

add_executable(bws_publish_pattern publish_pattern.cpp)
target_link_libraries(bws_publish_pattern PRIVATE bws_msgs)
find_program(BWS_LCM_LOGGER lcm-logger)
if(NOT BWS_LCM_LOGGER)
  set(BWS_LCM_LOGGER "lcm-logger-not-found")  # the test then skips, naming liblcm-bin
endif()
add_test(NAME msgs.lcm_logger_roundtrip
  COMMAND ${BWS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/lcm_logger_roundtrip.py
          $<TARGET_FILE:bws_publish_pattern> ${BWS_LCM_LOGGER} ${CMAKE_CURRENT_BINARY_DIR}/roundtrip)
set_tests_properties(msgs.lcm_logger_roundtrip PROPERTIES
  ENVIRONMENT "${py_path};PYTHONDONTWRITEBYTECODE=1" SKIP_RETURN_CODE 77 TIMEOUT 120)
