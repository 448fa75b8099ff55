// bws_lua_test_runner DIR [--lib LIBDIR]: runs DIR/*_test.lua in the sandbox
// (require reaches LIBDIR, default DIR/..). Exit 0 only if every file passes.

#include <cstring>
#include <filesystem>
#include <iostream>

#include "bindings/lua_lib_testing.hpp"

int main(int argc, char** argv) {
  if (argc != 2 && !(argc == 4 && std::strcmp(argv[2], "--lib") == 0)) {
    std::cerr << "usage: bws_lua_test_runner DIR [--lib LIBDIR]\n";
    return 2;
  }
  const std::string dir = argv[1];
  const std::string lib = argc == 4 ? argv[3] : std::filesystem::path(dir).parent_path().string();
  try {
    const bws::test::LuaLibTestResult r = bws::test::run_lua_lib_tests(dir, lib, std::cout);
    if (r.files == 0) {
      std::cerr << dir << ": no *_test.lua files\n";
      return 1;
    }
    return r.failed_files == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "bws_lua_test_runner: " << e.what() << "\n";
    return 1;
  }
}
