// bws console: the interactive Lua console of a running session (docs/console.md).
//   bws console [SESSION_DIR|SOCKET]
// Connects to the session's owner-only local socket (SESSION_DIR/console.sock
// by default), sends each line as a Lua chunk and prints the reply; a ping
// every 100 ms is the heartbeat the session's link watch needs. On a terminal:
// line editing, history (~/.bws_console_history, mode 0600) and completion of
// bws.* names from the API description (libedit). Not on a terminal: reads
// lines from stdin, prints replies (scripts and tests).
// Exit 0 on EOF / quit / the session ending, 1 when it cannot connect (naming
// the path and why) or the link breaks.
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "lua/api.hpp"
#include "session/console/unix_address.hpp"
#include "session/console/wire.hpp"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <iostream>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#ifdef BWS_HAVE_LIBEDIT
#include <editline/readline.h>
#endif

namespace bws::app {
namespace {

// A failure the user sees as one line, exit 1.
struct ConsoleFailure {
  std::string message;
};

std::string socket_path_for(const std::string& arg) {
  struct stat st{};
  if (stat(arg.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return arg + "/console.sock";
  return arg;
}

int connect_to(const std::string& path) {
  int err = 0;
  try {
    const console::UnixAddress addr(path);  // a long path goes through its directory
    const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw ConsoleFailure{std::string("cannot create a socket: ") + std::strerror(errno)};
    if (connect(fd, addr.get(), addr.size()) == 0) return fd;
    err = errno;
    close(fd);
  } catch (const std::system_error& e) {
    err = e.code().value();
  } catch (const Error& e) {
    throw ConsoleFailure{e.what()};
  }
  if (err == ENOENT) throw ConsoleFailure{"no console socket at " + path + " (is the session running with --console?)"};
  if (err == EACCES || err == EPERM)
    throw ConsoleFailure{"permission denied on " + path + " (the console is owner-only: run as the session's user)"};
  if (err == ECONNREFUSED)
    throw ConsoleFailure{"nobody is listening on " + path + " (a stale socket: the session has ended)"};
  throw ConsoleFailure{"cannot connect to " + path + ": " + std::strerror(err)};
}

class Link {
 public:
  Link(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  ~Link() {
    stop_heartbeat();
    close(fd_);
  }

  void send_line(const std::string& line) {
    std::lock_guard<std::mutex> lock(write_);
    std::string s = line + "\n";
    for (size_t off = 0; off < s.size();) {
      const ssize_t n = ::send(fd_, s.data() + off, s.size() - off, MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        broken_ = true;
        return;
      }
      off += static_cast<size_t>(n);
    }
  }

  // The next line from the server; false when the connection closed.
  bool read_line(std::string* line, int timeout_ms = -1) {
    for (;;) {
      const size_t nl = in_.find('\n');
      if (nl != std::string::npos) {
        *line = in_.substr(0, nl);
        in_.erase(0, nl + 1);
        return true;
      }
      pollfd p{fd_, POLLIN, 0};
      const int rc = ::poll(&p, 1, timeout_ms);
      if (rc < 0 && errno == EINTR) continue;
      if (rc == 0) throw ConsoleFailure{path_ + ": no answer from the session within " + std::to_string(timeout_ms) + " ms"};
      char buf[8192];
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return false;
      in_.append(buf, static_cast<size_t>(n));
    }
  }

  // A line the server sent unasked (its "bye"), without waiting; "" when the
  // connection closed.
  bool pending(std::string* line) {
    pollfd p{fd_, POLLIN, 0};
    if (in_.find('\n') == std::string::npos && ::poll(&p, 1, 0) > 0) {
      char buf[8192];
      const ssize_t n = recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
      if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
        *line = "";
        return true;
      }
      if (n > 0) in_.append(buf, static_cast<size_t>(n));
    }
    const size_t nl = in_.find('\n');
    if (nl == std::string::npos) return false;
    *line = in_.substr(0, nl);
    in_.erase(0, nl + 1);
    return true;
  }

  bool broken() {
    std::lock_guard<std::mutex> lock(write_);
    return broken_;
  }

  void start_heartbeat() {
    beat_ = std::thread([this] {
      const auto period = std::chrono::milliseconds(static_cast<int>(console::kHeartbeatPeriodS * 1000));
      while (!stop_) {
        send_line("ping");
        std::unique_lock<std::mutex> lock(sleep_);
        wake_.wait_for(lock, period, [this] { return stop_.load(); });
      }
    });
  }
  void stop_heartbeat() {
    stop_ = true;
    wake_.notify_all();
    if (beat_.joinable()) beat_.join();
  }

 private:
  int fd_;
  std::string path_;
  std::string in_;
  std::mutex write_, sleep_;
  std::condition_variable wake_;
  std::atomic<bool> stop_{false};
  std::thread beat_;
  bool broken_ = false;
};

// What the user types: a line, or nothing at EOF.
class Input {
 public:
  explicit Input(bool interactive) : interactive_(interactive) {
#ifdef BWS_HAVE_LIBEDIT
    if (!interactive_) return;
    if (const char* home = std::getenv("HOME")) history_ = std::string(home) + "/.bws_console_history";
    using_history();
    if (!history_.empty()) read_history(history_.c_str());
    rl_readline_name = "bws";
    rl_attempted_completion_function = complete;
    static char breaks[] = " \t\n\"'(),=;{}[]+-*/%^~<>#";
    rl_basic_word_break_characters = breaks;
#endif
  }
  ~Input() {
#ifdef BWS_HAVE_LIBEDIT
    if (!interactive_ || history_.empty()) return;
    // Created owner-only before writing: the history holds what was typed in a session.
    const int fd = open(history_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0600);
    if (fd >= 0) {
      fchmod(fd, 0600);
      close(fd);
      write_history(history_.c_str());
    }
#endif
  }

  bool next(const char* prompt, std::string* line) {
#ifdef BWS_HAVE_LIBEDIT
    if (interactive_) {
      char* s = readline(prompt);
      if (s == nullptr) return false;
      *line = s;
      std::free(s);
      if (!line->empty()) add_history(line->c_str());
      return true;
    }
#endif
    if (interactive_) {
      std::fputs(prompt, stdout);
      std::fflush(stdout);
    }
    return static_cast<bool>(std::getline(std::cin, *line));
  }

 private:
#ifdef BWS_HAVE_LIBEDIT
  // Completion candidates: bws, its modules and every function of the API description.
  static const std::vector<std::string>& names() {
    static const std::vector<std::string> all = [] {
      std::vector<std::string> n{"bws"};
      for (const lua::ApiModule& m : lua::api_modules()) n.push_back(std::string("bws.") + m.name);
      for (const lua::ApiFunction& f : lua::api_functions()) n.push_back(f.full_name);
      return n;
    }();
    return all;
  }
  static char* generate(const char* text, int state) {
    static size_t next_index = 0;
    if (state == 0) next_index = 0;
    const size_t len = std::strlen(text);
    while (next_index < names().size()) {
      const std::string& n = names()[next_index++];
      if (n.compare(0, len, text) == 0) return strdup(n.c_str());
    }
    return nullptr;
  }
  static char** complete(const char* text, int, int) {
    rl_attempted_completion_over = 1;   // no file names
    rl_completion_append_character = '\0';  // "bws.lift" goes on to ".set_beta", a function to "("
    return rl_completion_matches(text, generate);
  }
  std::string history_;
#endif
  bool interactive_;
};

bool is_quit(const std::string& line) { return line == "quit" || line == "exit" || line == ".quit"; }

int run_console(const std::string& path, bool interactive) {
  Link link(connect_to(path), path);
  std::string hello;
  if (!link.read_line(&hello, 5000)) throw ConsoleFailure{path + ": the session closed the connection at once"};
  std::string verb, rest;
  console::split_verb(hello, &verb, &rest);
  if (verb == "busy") throw ConsoleFailure{path + ": " + console::unescape(rest)};
  if (hello.rfind(console::kHello, 0) != 0) throw ConsoleFailure{path + ": not a bws console (it said '" + hello + "')"};
  link.start_heartbeat();
  if (interactive)
    std::printf("bws console: %s\n(Lua; bws.* has the protocol API; tab completes; 'quit' or Ctrl-D leaves)\n",
                terminal_safe(console::unescape(hello.substr(std::strlen(console::kHello)))).c_str() + 1);
  Input input(interactive);
  bool more = false;
  std::string line;
  while (input.next(more ? "bws>> " : "bws> ", &line)) {
    std::string unasked;
    if (link.pending(&unasked)) {
      console::split_verb(unasked, &verb, &rest);
      std::fprintf(stderr, "bws console: %s\n",
                   verb == "bye" ? ("the session closed the console: " + terminal_safe(console::unescape(rest))).c_str()
                                 : ("the connection to " + path + " was lost").c_str());
      return verb == "bye" ? 0 : 1;
    }
    if (!more && is_quit(line)) break;
    if (!more && line.empty()) continue;
    const std::string request = "eval " + console::escape(line);
    if (request.size() + 1 > console::kMaxLineBytes) {
      // The session would end the connection over it (and the reason would
      // be lost in the reset): refused here, the console stays connected.
      std::fprintf(stderr, "bws console: a line of %zu bytes is longer than a console line may be (%zu bytes on the wire); not sent\n",
                   line.size(), console::kMaxLineBytes);
      continue;
    }
    link.send_line(request);
    std::string reply;
    if (link.broken() || !link.read_line(&reply)) throw ConsoleFailure{"the connection to " + path + " was lost"};
    console::split_verb(reply, &verb, &rest);
    more = verb == "more";
    if (verb == "ok" || verb == "error") {
      // Results can hold any string a script made: its lines and tabs are
      // kept, its control characters shown escaped.
      const std::string text = terminal_safe(console::unescape(rest), true);
      if (!text.empty()) std::printf("%s\n", text.c_str());
      std::fflush(stdout);
    } else if (verb == "bye") {
      std::fprintf(stderr, "bws console: the session closed the console: %s\n",
                   terminal_safe(console::unescape(rest)).c_str());
      return 0;
    } else if (!more) {
      throw ConsoleFailure{path + ": unexpected reply '" + reply + "'"};
    }
  }
  link.send_line("quit");
  return 0;
}

}  // namespace

int cmd_console(const std::vector<std::string>& argv) {
  const Args args("console",
                  "The interactive Lua console of a session run with --console (docs/console.md): each line is\n"
                  "evaluated in the session with the protocol API (bws.*), within the envelope, and logged on\n"
                  "BWS_CONSOLE. SESSION_DIR means SESSION_DIR/console.sock. Exit 0 on EOF or quit, 1 when it\n"
                  "cannot connect (no such socket, permission, busy) or the link breaks.",
                  {}, {"SESSION_DIR|SOCKET"}, argv);
  if (args.print_help_if_requested()) return 0;
  std::signal(SIGPIPE, SIG_IGN);
  const std::string path = socket_path_for(args.positional(0));
  try {
    return run_console(path, isatty(STDIN_FILENO) != 0 && isatty(STDOUT_FILENO) != 0);
  } catch (const ConsoleFailure& f) {
    std::fprintf(stderr, "bws console: %s\n", f.message.c_str());
    return 1;
  }
}

}  // namespace bws::app
