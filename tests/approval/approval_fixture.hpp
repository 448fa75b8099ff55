#pragma once
// A throw-away repository (protocols/, scripts/lib/, the repo's test key) in
// the test temp dir, so approval tests never touch the real protocols/.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace approval_test {

namespace fs = std::filesystem;

inline fs::path source_dir() {
  const char* src = std::getenv("BWS_SOURCE_DIR");
  return src ? fs::path(src) : fs::path(".");
}

inline void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class Repo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root = fs::path(::testing::TempDir()) / (std::string("bws_approval_") + info->test_suite_name() + "_" + info->name());
    fs::remove_all(root);
    fs::create_directories(root / "protocols" / "keys");
    fs::create_directories(root / "scripts" / "lib");
    // The repository's one private key, for tests only: it lives under
    // tests/, never in protocols/keys/, so the clinic never trusts it.
    for (const char* f : {"test-key.key", "test-key.pub"})
      fs::copy_file(source_dir() / "tests" / "approval" / "keys" / f, root / "protocols" / "keys" / f);
    write(root / "scripts/lib/util.lua", "local M = {}\nfunction M.clamp(x, a, b) return math.max(a, math.min(b, x)) end\nreturn M\n");
    write(root / "scripts/lib/gait/phases.lua", "local util = require(\"util\")\nreturn { stance = 0.6 }\n");
    write(root / "protocols/walk.lua",
          "-- A walking protocol.\nlocal phases = require \"gait.phases\"\nlocal util = require 'util'\n"
          "phase(\"warm-up\", function() speed(0.6) end)\n");
    write(root / "models/m.bwsm", "model bytes\n");
    write(root / "devices/lift.json", "{\"name\": \"lift\"}\n");
  }
  void TearDown() override { fs::remove_all(root); }

  fs::path protocol() const { return root / "protocols/walk.lua"; }
  fs::path record() const { return root / "protocols/approvals/walk.json"; }
  fs::path test_key() const { return root / "protocols/keys/test-key.key"; }

  fs::path root;
};

}  // namespace approval_test
