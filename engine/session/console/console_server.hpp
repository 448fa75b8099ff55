#pragma once
// ConsoleServer: the console's local socket (docs/console.md). A Unix-domain
// stream socket, owner-only: the socket file is mode 0600 inside a directory
// that must be the user's own and mode 0700 (created so when missing), and a
// client whose peer uid is not ours is refused. One client at a time: a second
// is told "busy console busy: ..." and closed. Nothing here blocks: poll() is
// called by the session thread between ticks (ConsoleDriver::on_sample) and
// accepts, reads and writes only what is ready.
//
// Inputs : connections and lines on the socket (the wire.hpp protocol).
// Outputs: events (connected, requests, heartbeats, quit, disconnected,
//          refused) for the driver; the replies it is given, queued and sent
//          as the socket accepts them.
// Errors : the constructor throws bws::Error naming the path: the path
//          exists and is not a socket, is a live socket (another session),
//          its directory is not owner-only, or its file name alone is too
//          long for a socket. A long path is fine (unix_address.hpp).
//          A stale socket (nobody listening) is replaced.

#include <cstddef>
#include <string>
#include <vector>

namespace bws::console {

class ConsoleServer {
 public:
  static std::string default_path(const std::string& session_dir);  // <session_dir>/console.sock

  explicit ConsoleServer(std::string path);
  ~ConsoleServer();  // closes the client and the socket, removes the socket file
  ConsoleServer(const ConsoleServer&) = delete;
  ConsoleServer& operator=(const ConsoleServer&) = delete;

  struct Event {
    enum class Kind { Connected, Eval, Ping, Quit, Disconnected, Refused };
    Kind kind;
    std::string text;  // Eval: the chunk (unescaped); Disconnected / Refused: why
  };
  // Accepts, reads and flushes what is ready; appends what happened to `out`.
  void poll(std::vector<Event>& out);
  // Queues one reply line (verb and escaped text: use the wire.hpp verbs);
  // dropped without a client. Sent by this and the next polls.
  void send(const std::string& verb, const std::string& text = "");
  // Sends what the socket takes now of the queued replies (poll() does too).
  void flush();
  // Says "bye <reason>", flushes what the socket takes now, and closes the client.
  void close_client(const std::string& reason);

  bool connected() const { return client_ >= 0; }
  const std::string& path() const { return path_; }

 private:
  void accept_ready(std::vector<Event>& out);
  void read_ready(std::vector<Event>& out);
  void drop(const std::string& why);  // closes the client; a Disconnected event at the next poll's end

  std::string path_;
  int listen_fd_ = -1;
  int client_ = -1;
  std::string in_, out_;
  std::vector<Event> pending_;
};

}  // namespace bws::console
