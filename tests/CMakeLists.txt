find_package(GTest REQUIRED)
include(GoogleTest)

# bws_add_test(NAME [SERIAL] SOURCES... LIBS ...): one gtest binary registered
# with ctest. SERIAL: its tests run alone (ctest RUN_SERIAL), for tests whose
# real-time sessions would starve, or be starved by, tests running beside them.
function(bws_add_test name)
  cmake_parse_arguments(T "SERIAL" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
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
