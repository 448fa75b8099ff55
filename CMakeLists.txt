cmake_minimum_required(VERSION 3.25)
project(bws VERSION 0.1.0 LANGUAGES C CXX)

# bws: research platform for body-weight-support treadmill training.
# Layout and data flow: docs/architecture.md. Dependencies point one way:
# app -> session -> (kinematics, subject, ...) -> core.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(BWS_WERROR "Treat compiler warnings as errors" OFF)
option(BWS_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(BWS_BUILD_TESTS "Build the test suite" ON)
option(BWS_BUILD_BENCH "Build the benchmarks (tests/bench)" ON)

# (C++-only flags are kept from the one C file, bindings/lua/budgeted_library.c.)
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow=local $<$<COMPILE_LANGUAGE:CXX>:-Wno-deprecated-copy>)
if(BWS_WERROR)
  add_compile_options(-Werror)
endif()
# Unity builds (-DCMAKE_UNITY_BUILD=ON, what tools/test uses: docs/testing.md)
# compile each batch of a target's sources as one file, so GCC sees the .cpp
# files after the first as headers, and warns about a class there that uses a
# type from that file's anonymous namespace (a gtest TEST_F on a fixture in
# one): meaningful for real headers only, which the non-unity build checks.
if(CMAKE_UNITY_BUILD)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wno-subobject-linkage>)
endif()
if(BWS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- dependencies: all found from the start; each is used by the part that needs it.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(Lua 5.4 EXACT REQUIRED)
find_package(ompl REQUIRED)        # gives OMPL_INCLUDE_DIRS / OMPL_LIBRARIES, no target
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
pkg_check_modules(SOCKETCAN REQUIRED IMPORTED_TARGET libsocketcan)
find_package(Threads REQUIRED)
find_program(LCM_GEN lcm-gen REQUIRED)
find_program(BWS_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)

# OMPL ships no imported target; wrap its variables once so users link a target.
add_library(bws_ompl INTERFACE)
target_include_directories(bws_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(bws_ompl INTERFACE ${OMPL_LIBRARIES})

# Lua 5.4 through the FindLua variables, wrapped as a target for the bindings.
add_library(bws_lua INTERFACE)
target_include_directories(bws_lua SYSTEM INTERFACE ${LUA_INCLUDE_DIR})
target_link_libraries(bws_lua INTERFACE ${LUA_LIBRARIES})

add_subdirectory(engine)
add_subdirectory(hardware)
add_subdirectory(bindings)

if(BWS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
