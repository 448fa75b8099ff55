find_package(GTest REQUIRED)
include(GoogleTest)

# Test sources compile at -O0 in every build type, with one precompiled header
# shared by every test binary. Why: test sources are half of a cold build's
# compile time (CI builds twice; more than half under the sanitizers) and are
# glue around the engine, whose libraries keep the build type's flags; -O1
# and the PCH took a typical test source from 10.1 to 5.1 s, -O0 halved a
# sanitized one again (docs/testing.md "Build time"). A PCH that GCC
# finds incompatible with a target's flags is not an error: the listed
# headers are then parsed as usual.
# The PCH is only used by a compile whose macro-defining flags match its own:
# every test source gets the same -pthread and -fno-strict-aliasing (both
# come from some of the engine's libraries: Threads, bws_msgs' LCM decoding).
set(BWS_TEST_COMPILE_OPTIONS -O0 -pthread -fno-strict-aliasing)
add_library(bws_test_pch OBJECT support/pch_anchor.cpp)
target_link_libraries(bws_test_pch PRIVATE GTest::gtest)
target_compile_options(bws_test_pch PRIVATE ${BWS_TEST_COMPILE_OPTIONS})
target_precompile_headers(bws_test_pch PRIVATE
  <gtest/gtest.h> <gmock/gmock.h> <nlohmann/json.hpp>
  <algorithm> <array> <cmath> <cstdint> <cstdio> <cstdlib> <cstring> <filesystem> <fstream>
  <functional> <map> <memory> <sstream> <string> <vector>)

# The main() of every test binary, so that a failed SetUpTestSuite fails its
# tests instead of passing as skipped (support/test_main.cpp says why).
add_library(bws_test_main STATIC support/test_main.cpp)
target_link_libraries(bws_test_main PUBLIC GTest::gtest)
target_compile_options(bws_test_main PRIVATE ${BWS_TEST_COMPILE_OPTIONS})
add_executable(test_main_selfcheck support/test_main_selfcheck.cpp)
target_link_libraries(test_main_selfcheck PRIVATE bws_test_main)
add_test(NAME test_main.a_failed_suite_setup_fails_the_run
  COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:test_main_selfcheck> -P ${CMAKE_CURRENT_SOURCE_DIR}/support/check_test_main.cmake)

# bws_add_test(NAME [SERIAL] SOURCES... LIBS ...): one gtest binary registered
# with ctest. SERIAL: its tests run alone (ctest RUN_SERIAL), for tests whose
# real-time sessions would starve, or be starved by, tests running beside them.
function(bws_add_test name)
  cmake_parse_arguments(T "SERIAL" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest bws_test_main)
  target_compile_options(${name} PRIVATE ${BWS_TEST_COMPILE_OPTIONS})
  target_precompile_headers(${name} REUSE_FROM bws_test_pch)
  # tests/support/: helpers shared by test binaries (e.g. the counting allocator).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  set(serial FALSE)
  if(T_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "BWS_SOURCE_DIR=${PROJECT_SOURCE_DIR}" RUN_SERIAL ${serial})
endfunction()

add_subdirectory(core)
add_subdirectory(msgs)
add_subdirectory(subject)
add_subdirectory(kinematics)
add_subdirectory(estimation)
add_subdirectory(datasets)
add_subdirectory(session)
add_subdirectory(approval)
foreach(dir motion identification hardware report analysis)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
add_subdirectory(integration)
add_subdirectory(bindings)
add_subdirectory(notebooks)  # notebooks/ executed with nbconvert (issue 6 §5)
add_subdirectory(regression)  # replayed walker logs against goldens
if(BWS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
