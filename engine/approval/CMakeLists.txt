# approval: signed approval records of protocol files (docs/approval.md).
# Ed25519 and base64 come from libsodium; SHA-256 from core (OpenSSL).
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
add_library(bws_approval crypto.cpp lua_requires.cpp record.cpp approval.cpp)
target_include_directories(bws_approval PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_approval PUBLIC bws_core PRIVATE PkgConfig::SODIUM)
