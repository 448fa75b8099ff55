#pragma once
// Shared by the binding tests: protocol files in a temporary folder and a
// loop that steps a runner the way a session does (0.1 s per step).

#include <fstream>
#include <string>

#include "bindings/fake_host.hpp"
#include "lua/protocol_runner.hpp"
#include "support/temp_dir.hpp"

namespace bws::test {

inline std::string write_file(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path.string();
}

// Steps until the runner leaves Running or max_steps pass; host.now follows the step clock.
inline lua::ProtocolRunner::Status run_steps(lua::ProtocolRunner& runner, FakeHost& host, int max_steps = 1000) {
  for (int i = 0; i < max_steps && runner.status() == lua::ProtocolRunner::Status::Running; ++i) {
    runner.step(host.now);
    host.now += 0.1;
  }
  return runner.status();
}

}  // namespace bws::test
