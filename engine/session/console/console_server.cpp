#include "session/console/console_server.hpp"

#include "core/error.hpp"
#include "session/console/unix_address.hpp"
#include "session/console/wire.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>

namespace bws::console {
namespace {

constexpr std::size_t kMaxQueuedBytes = 4u << 20;  // a client that stops reading is dropped past this

std::string sys_error(const std::string& what, const std::string& path) {
  return "console: " + what + " " + path + ": " + std::strerror(errno);
}

std::string parent_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

// The socket's directory: ours and owner-only, so nobody else can even reach
// the socket file (some systems ignore a socket file's own mode).
void check_directory(const std::string& dir) {
  struct stat st{};
  if (lstat(dir.c_str(), &st) != 0) {
    if (errno != ENOENT) throw Error(sys_error("cannot inspect the socket directory", dir));
    if (mkdir(dir.c_str(), 0700) != 0) throw Error(sys_error("cannot create the socket directory", dir));
    return;
  }
  if (!S_ISDIR(st.st_mode)) throw Error("console: " + dir + " is not a directory (the socket's directory)");
  if (st.st_uid != geteuid())
    throw Error("console: the socket directory " + dir + " belongs to uid " + std::to_string(st.st_uid) +
                ", not to this user; the console needs a directory of its own");
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    throw Error("console: the socket directory " + dir + " is mode " + mode +
                "; the console needs an owner-only directory (chmod 700 " + dir + ")");
  }
}

// An existing path: a stale socket (nobody accepts) is removed; anything else stops us.
void clear_stale(const std::string& path, const UnixAddress& addr) {
  struct stat st{};
  if (lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    throw Error(sys_error("cannot inspect", path));
  }
  if (!S_ISSOCK(st.st_mode)) throw Error("console: " + path + " exists and is not a socket; refusing to replace it");
  const int probe = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (probe < 0) throw Error(sys_error("cannot create a socket for", path));
  const int rc = connect(probe, addr.get(), addr.size());
  const int err = errno;
  close(probe);
  if (rc == 0) throw Error("console: " + path + " is in use (another session's console is listening there)");
  if (err != ECONNREFUSED) {
    errno = err;
    throw Error(sys_error("cannot probe the existing socket", path));
  }
  if (unlink(path.c_str()) != 0) throw Error(sys_error("cannot remove the stale socket", path));
}

// One short line to a socket that is about to be closed; whatever it does not take now is lost.
bool send_all_nowait(int fd, const std::string& line) {
  return ::send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT) == static_cast<ssize_t>(line.size());
}

}  // namespace

std::string ConsoleServer::default_path(const std::string& session_dir) { return session_dir + "/console.sock"; }

ConsoleServer::ConsoleServer(std::string path) : path_(std::move(path)) {
  check_directory(parent_of(path_));
  const UnixAddress addr = [&] {
    try {
      return UnixAddress(path_);
    } catch (const std::system_error& e) {
      throw Error("console: " + std::string(e.what()));
    }
  }();
  clear_stale(path_, addr);
  listen_fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw Error(sys_error("cannot create a socket for", path_));
  if (bind(listen_fd_, addr.get(), addr.size()) != 0) {
    const std::string msg = sys_error("cannot bind", path_);
    close(listen_fd_);
    throw Error(msg);
  }
  // The directory already keeps others out; the file's mode says so too.
  if (chmod(path_.c_str(), 0600) != 0 || listen(listen_fd_, 4) != 0) {
    const std::string msg = sys_error("cannot set up", path_);
    close(listen_fd_);
    unlink(path_.c_str());
    throw Error(msg);
  }
}

ConsoleServer::~ConsoleServer() {
  if (client_ >= 0) close(client_);
  if (listen_fd_ >= 0) {
    close(listen_fd_);
    unlink(path_.c_str());
  }
}

void ConsoleServer::poll(std::vector<Event>& out) {
  // Read before accepting, so a client that left and one that arrives in the
  // same poll are told apart (the newcomer is not "busy").
  auto take_pending = [&] {
    out.insert(out.end(), pending_.begin(), pending_.end());
    pending_.clear();
  };
  take_pending();  // a drop since the last poll (a reply the client would not take)
  if (client_ >= 0) read_ready(out);
  take_pending();
  accept_ready(out);
  if (client_ >= 0) flush();
  take_pending();
}

void ConsoleServer::accept_ready(std::vector<Event>& out) {
  for (;;) {
    const int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;  // EAGAIN: nobody waiting (other errors: try again next poll)
    ucred cred{};
    socklen_t len = sizeof cred;
    std::string refuse;
    if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0 || cred.uid != geteuid())
      refuse = "refused: the console is owner-only (peer uid " + std::to_string(cred.uid) + ")";
    else if (client_ >= 0)
      refuse = "console busy: another client is connected to " + path_ + " (one console at a time)";
    if (!refuse.empty()) {
      const std::string line = "busy " + refuse + "\n";
      send_all_nowait(fd, line);
      close(fd);
      out.push_back({Event::Kind::Refused, refuse});
      continue;
    }
    client_ = fd;
    in_.clear();
    out_.clear();
    out.push_back({Event::Kind::Connected, ""});
  }
}

void ConsoleServer::read_ready(std::vector<Event>& out) {
  char buf[8192];
  std::string closed;  // why the connection ended; the lines before it still count
  for (;;) {
    const ssize_t n = recv(client_, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) {
      in_.append(buf, static_cast<size_t>(n));
      continue;
    }
    if (n == 0) closed = "the client closed the connection";
    else if (errno == EINTR) continue;
    else if (errno != EAGAIN && errno != EWOULDBLOCK) closed = std::string("the connection failed: ") + std::strerror(errno);
    break;
  }
  size_t start = 0;
  for (size_t nl; (nl = in_.find('\n', start)) != std::string::npos; start = nl + 1) {
    std::string line = in_.substr(start, nl - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::string verb, rest;
    split_verb(line, &verb, &rest);
    if (verb == "eval") out.push_back({Event::Kind::Eval, unescape(rest)});
    else if (verb == "ping") out.push_back({Event::Kind::Ping, ""});
    else if (verb == "quit") out.push_back({Event::Kind::Quit, ""});
    else if (!line.empty()) send("error", "console:1: unknown request '" + verb + "' (expected eval, ping or quit)");
  }
  in_.erase(0, start);
  if (!closed.empty()) {
    drop(closed);
  } else if (in_.size() > kMaxLineBytes) {
    send("bye", "line longer than " + std::to_string(kMaxLineBytes) + " bytes");
    flush();
    drop("a line longer than " + std::to_string(kMaxLineBytes) + " bytes");
  }
}

void ConsoleServer::send(const std::string& verb, const std::string& text) {
  if (client_ < 0) return;
  out_ += verb;
  if (!text.empty() || verb == "ok") {
    out_ += ' ';
    out_ += escape(text);
  }
  out_ += '\n';
}

void ConsoleServer::flush() {
  while (client_ >= 0 && !out_.empty()) {
    const ssize_t n = ::send(client_, out_.data(), out_.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      out_.erase(0, static_cast<size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    break;  // EAGAIN: the rest at the next poll; EPIPE: the read side reports the close
  }
  if (out_.size() > kMaxQueuedBytes) drop("the client stopped reading replies");
}

void ConsoleServer::close_client(const std::string& reason) {
  if (client_ < 0) return;
  send("bye", reason);
  flush();
  drop(reason);
}

void ConsoleServer::drop(const std::string& why) {
  if (client_ < 0) return;
  close(client_);
  client_ = -1;
  in_.clear();
  out_.clear();
  pending_.push_back({Event::Kind::Disconnected, why});
}

}  // namespace bws::console
