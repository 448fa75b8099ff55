# core: vocabulary types, rotation maths, seeded randomness, errors, SHA-256.
add_library(bws_core types.cpp rotation.cpp rng.cpp error.cpp mounting.cpp clock.cpp devices.cpp device_config.cpp subject_file.cpp strict_json.cpp sha256.cpp thread_role.cpp input_file.cpp text.cpp)
target_include_directories(bws_core PUBLIC ${PROJECT_SOURCE_DIR}/engine)
find_package(OpenSSL REQUIRED)  # libcrypto: SHA-256 (core/sha256.hpp)
target_link_libraries(bws_core PUBLIC Eigen3::Eigen PRIVATE OpenSSL::Crypto)

# Version header (git revision as of configure time; "unknown" outside a checkout).
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} rev-parse --short=12 HEAD
                OUTPUT_VARIABLE BWS_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE _git_rc)
if(NOT _git_rc EQUAL 0 OR NOT BWS_GIT_REVISION)
  set(BWS_GIT_REVISION unknown)
endif()
configure_file(version.hpp.in ${PROJECT_BINARY_DIR}/generated/core/version.hpp @ONLY)
target_include_directories(bws_core PUBLIC ${PROJECT_BINARY_DIR}/generated)
