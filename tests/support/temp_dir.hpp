#pragma once
// A fresh directory under /tmp for one test, removed with everything in it
// when the test ends.

#include <stdlib.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace bws::test {

class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "bws-test") {
    std::string tmpl = "/tmp/" + prefix + "-XXXXXX";
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + tmpl);
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace bws::test
