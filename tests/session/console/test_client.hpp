#pragma once
// A console client for tests: a real Unix-socket connection, driven step by
// step (non-blocking reads), so a test decides exactly when it talks.

#include "session/console/unix_address.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <sys/socket.h>
#include <unistd.h>
#include <vector>

namespace bws::test {

class ConsoleClient {
 public:
  explicit ConsoleClient(const std::string& path) {
    fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const console::UnixAddress a(path);
    if (connect(fd_, a.get(), a.size()) != 0)
      throw std::runtime_error("connect " + path + ": " + std::strerror(errno));
  }
  ~ConsoleClient() { close(); }
  ConsoleClient(const ConsoleClient&) = delete;
  ConsoleClient& operator=(const ConsoleClient&) = delete;

  void send(const std::string& line) {
    const std::string s = line + "\n";
    if (::send(fd_, s.data(), s.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(s.size()))
      throw std::runtime_error("send failed");
  }
  // Every complete line received so far (non-blocking).
  std::vector<std::string> lines() {
    char buf[4096];
    for (;;) {
      const ssize_t n = recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
      if (n > 0) {
        in_.append(buf, static_cast<size_t>(n));
        continue;
      }
      if (n == 0) eof_ = true;
      break;
    }
    std::vector<std::string> out;
    for (size_t nl; (nl = in_.find('\n')) != std::string::npos; in_.erase(0, nl + 1)) out.push_back(in_.substr(0, nl));
    return out;
  }
  bool eof() const { return eof_; }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
  std::string in_;
  bool eof_ = false;
};

}  // namespace bws::test
