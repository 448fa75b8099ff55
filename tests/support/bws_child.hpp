#pragma once
// A `bws` subcommand as a child process for tests that need a second program
// on the bus (`bws sim-drive`, `bws sim-rig`): stdout and stderr go to a log
// file; the child is stopped (SIGTERM, then SIGKILL) when this goes out of
// scope. Needs BWS_BINARY defined to the bws executable.
#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <fstream>
#include <spawn.h>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <vector>

extern char** environ;

namespace bws_test {

class BwsChild {
 public:
  BwsChild(std::vector<std::string> args, const std::string& log) : log_(log) {
    args.insert(args.begin(), BWS_BINARY);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    if (posix_spawn(&pid_, BWS_BINARY, &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~BwsChild() {
    if (pid_ <= 0) return;
    if (!exited_within(std::chrono::milliseconds(0))) {
      ::kill(pid_, SIGTERM);
      if (!exited_within(std::chrono::seconds(2))) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
      }
    }
  }
  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  // Waits (bounded) for the child to exit; true with its exit status in status().
  bool exited_within(std::chrono::milliseconds limit) {
    if (reaped_) return true;
    const auto deadline = std::chrono::steady_clock::now() + limit;
    do {
      if (::waitpid(pid_, &status_, WNOHANG) == pid_) return reaped_ = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    } while (std::chrono::steady_clock::now() < deadline);
    return false;
  }
  int status() const { return status_; }
  // Waits (bounded) until the child's log holds `text`, e.g. the line a
  // server prints once its socket is bound; false if the child exits first.
  // A peer started before that may lose its first datagrams.
  bool printed_within(const std::string& text, std::chrono::milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    auto logged = [&] {
      std::ifstream in(log_);
      std::stringstream all;
      all << in.rdbuf();
      return all.str().find(text) != std::string::npos;
    };
    do {
      if (logged()) return true;
      // Read once more after an exit: the text may be its last line.
      if (exited_within(std::chrono::milliseconds(0))) return logged();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    } while (std::chrono::steady_clock::now() < deadline);
    return logged();
  }
  // SIGTERM and wait (SIGKILL after 5 s): the child ends as an operator ends it.
  void stop() {
    if (pid_ <= 0 || exited_within(std::chrono::milliseconds(0))) return;
    ::kill(pid_, SIGTERM);
    if (!exited_within(std::chrono::seconds(5))) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status_, 0);
      reaped_ = true;
    }
  }

 private:
  std::string log_;
  pid_t pid_ = -1;
  int status_ = 0;
  bool reaped_ = false;
};

}  // namespace bws_test
