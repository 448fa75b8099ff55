// bws monitor: a live, read-only view of a session on LCM (docs/monitor.md).
//   bws monitor [--lcm-url URL] [--for S] [--json] [--every S]
// On a terminal the table is redrawn in place (keys: p pause/resume the view,
// q quit); into a pipe or file one summary line per refresh; --json one object
// per refresh. Exit 0 normally (also at the end of a log played through LCM's
// file:// provider), 1 if LCM cannot be opened or receiving fails (naming the
// URL), 3 if --for elapsed without a single message.
//
// Read-only by construction: the only LCM calls are lcm_create, lcm_subscribe,
// lcm_get_fileno, lcm_handle and lcm_destroy -- there is no publish path, so
// the monitor cannot command anything (DESIGN.md §6: inbound LCM never commands
// the lift). The one datagram it causes is LCM's own: a udpm receiver sends
// itself one LCM_SELF_TEST message when it starts listening.
// tests/integration/monitor_live.py checks the source, the send syscalls
// (strace), and that a session's log is byte-identical with and without a monitor.
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/error.hpp"
#include "session/monitor/monitor_state.hpp"

#include <lcm/lcm.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>

namespace bws::app {
namespace {

constexpr const char* kDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";  // LCM's own default

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// The monitor's receive clock: monotonic seconds since it started.
class Clock {
 public:
  double now() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

struct Receiver {
  monitor::MonitorState state;
  const Clock* clock = nullptr;
  // Through the C API: LCM 1.3.1's C++ subscription trampolines trip UBSan
  // (docs/messages.md, "Two LCM 1.3.1 pitfalls").
  static void on_message(const lcm_recv_buf_t* rb, const char* channel, void* user) {
    auto* self = static_cast<Receiver*>(user);
    self->state.feed(channel, rb->data, rb->data_size, self->clock->now());
  }
};

// Keys on a terminal: no line buffering and no echo while the monitor runs;
// signals (Ctrl-C) stay on. Restored on every way out.
class RawKeys {
 public:
  RawKeys() {
    if (::isatty(STDIN_FILENO) == 0 || ::tcgetattr(STDIN_FILENO, &saved_) != 0) return;
    termios raw = saved_;
    raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    active_ = ::tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
  }
  ~RawKeys() {
    if (active_) ::tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  RawKeys(const RawKeys&) = delete;
  RawKeys& operator=(const RawKeys&) = delete;
  bool active() const { return active_; }

 private:
  termios saved_{};
  bool active_ = false;
};

struct LcmCloser {
  void operator()(lcm_t* l) const { lcm_destroy(l); }
};

// lcm_create reports why it failed on stderr ("Error: LCM provider "bogus" not
// found") and returns NULL. That text is caught and folded into the one-line
// error, so the operator gets one line naming the URL and the reason.
std::unique_ptr<lcm_t, LcmCloser> open_lcm(const std::string& url) {
  std::fflush(stderr);
  std::FILE* tmp = std::tmpfile();
  const int saved = tmp ? ::dup(STDERR_FILENO) : -1;
  const bool redirected = saved >= 0 && ::dup2(::fileno(tmp), STDERR_FILENO) >= 0;
  std::unique_ptr<lcm_t, LcmCloser> lcm(lcm_create(url.c_str()));
  std::string said;
  if (redirected) {
    std::fflush(stderr);
    ::dup2(saved, STDERR_FILENO);
    std::rewind(tmp);
    char b[256];
    while (std::fgets(b, sizeof b, tmp)) said += b;
  }
  if (saved >= 0) ::close(saved);
  if (tmp) std::fclose(tmp);
  if (!lcm) {
    for (char& c : said)
      if (c == '\n') c = ' ';
    while (!said.empty() && said.back() == ' ') said.pop_back();
    throw Error("cannot open LCM '" + url + "'" + (said.empty() ? std::string() : ": " + said));
  }
  if (!said.empty()) std::fputs(said.c_str(), stderr);  // a warning on success is passed on as it was
  return lcm;
}

int terminal_columns() {
  winsize w{};
  return ::ioctl(STDOUT_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 0 ? w.ws_col : 80;
}

// One frame drawn over the last: home the cursor, each line cut to the
// terminal's width (a wrapped line would shift everything below it) and
// cleared to its end (a shorter line must not leave the tail of a longer
// one), then clear whatever an earlier, taller frame left below.
std::string in_place(const std::string& frame, int columns) {
  std::string out = "\x1b[H";
  size_t start = 0;
  while (start < frame.size()) {
    size_t end = frame.find('\n', start);
    if (end == std::string::npos) end = frame.size();
    out.append(frame, start, std::min(end - start, static_cast<size_t>(columns)));
    out += "\x1b[K\n";
    start = end + 1;
  }
  return out + "\x1b[J";
}

}  // namespace

int cmd_monitor(const std::vector<std::string>& argv) {
  const Args args("monitor",
                  "A live, read-only view of a session on LCM: session clock; safety state and the last\n"
                  "transition with its cause; lift mode, position, force, r and beta; harness force; belt\n"
                  "speed; protocol phase and last message; per-IMU rate and age of the last valid sample;\n"
                  "the last gait cycle per side and the last CoM prediction; loop health; rates per\n"
                  "channel, flagging a channel that went silent. It only subscribes: it never publishes.\n"
                  "On a terminal the view is redrawn in place (p pauses the view, q quits); otherwise one\n"
                  "summary line per refresh. Exit 0 (also at the end of a file:// log); 1 if LCM cannot be\n"
                  "opened; 3 if --for elapsed and nothing was received. docs/monitor.md has examples.",
                  {{"lcm-url", "URL", "LCM provider to listen on", kDefaultUrl},
                   {"for", "S", "exit after S seconds (for scripts and tests)", ""},
                   {"json", "", "print one JSON object per refresh instead of the table", ""},
                   {"every", "S", "refresh period, 0.05 .. 60", "0.5"}},
                  {}, argv);
  if (args.print_help_if_requested()) return 0;
  const std::string url = args.str("lcm-url");
  const double every = args.number_in("every", 0.05, 60.0);
  const bool limited = args.has("for");
  const double for_s = limited ? args.number_in("for", 0.0, 1e7) : 0.0;
  const bool json = args.flag("json");
  const bool tty = !json && ::isatty(STDOUT_FILENO) != 0;

  const auto lcm = open_lcm(url);
  const bool from_log = url.rfind("file://", 0) == 0;
  Clock clock;
  Receiver rx;
  rx.clock = &clock;
  if (lcm_subscribe(lcm.get(), ".*", &Receiver::on_message, &rx) == nullptr)
    throw Error("LCM '" + url + "': cannot subscribe to every channel");
  const int fd = lcm_get_fileno(lcm.get());
  if (fd < 0) throw Error("LCM '" + url + "': cannot receive (for udpm: is there a multicast route?)");

  struct sigaction sa{};
  sa.sa_handler = on_signal;  // no SA_RESTART: poll() returns on Ctrl-C
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  RawKeys keys;
  if (tty) std::fputs("\x1b[?25l", stdout);  // hide the cursor while redrawing

  bool paused = false;
  auto show = [&](double now) {
    if (json) {
      std::printf("%s\n", rx.state.to_json(now).dump().c_str());
    } else if (tty) {
      const std::string frame = rx.state.render(now) + (keys.active() ? (paused ? "[paused: p resumes, q quits]\n"
                                                                                  : "[p pause, q quit]\n")
                                                                        : "");
      std::fputs(in_place(frame, terminal_columns()).c_str(), stdout);
    } else {
      std::printf("%s\n", rx.state.render_line(now).c_str());
    }
    std::fflush(stdout);
  };
  if (tty) std::fputs("\x1b[2J", stdout);

  double next = every;
  std::string failure;
  while (!g_stop) {
    const double now = clock.now();
    if (limited && now >= for_s) break;
    if (now >= next) {
      if (!paused) show(now);
      next += every * (1.0 + static_cast<double>(static_cast<long>((now - next) / every)));  // skip missed refreshes
    }
    double wait = next - now;
    if (limited) wait = std::min(wait, for_s - now);
    pollfd fds[2] = {{fd, POLLIN, 0}, {STDIN_FILENO, POLLIN, 0}};
    const int n = ::poll(fds, keys.active() ? 2 : 1, static_cast<int>(wait * 1e3) + 1);
    if (n < 0) continue;  // EINTR: the loop condition sees a signal
    if (fds[0].revents & (POLLERR | POLLHUP | POLLNVAL)) {
      if (!from_log) failure = "LCM '" + url + "': the receive socket failed";
      break;
    }
    if (fds[0].revents & POLLIN) {
      if (lcm_handle(lcm.get()) != 0) {
        // LCM's file:// provider (a log played into the monitor) fails its
        // handle at the end of the log: that is the end of the session, not
        // an error. Anywhere else the bus is gone.
        if (!from_log) failure = "LCM '" + url + "': receiving failed";
        break;
      }
    }
    if (keys.active() && (fds[1].revents & POLLIN)) {
      char c = 0;
      if (::read(STDIN_FILENO, &c, 1) == 1) {
        if (c == 'q' || c == 'Q') break;
        if (c == 'p' || c == 'P') {
          paused = !paused;
          show(clock.now());  // the banner says so at once
        }
      }
    }
  }
  const double end = clock.now();
  if (!paused || !tty) show(end);  // the final state: what scripts read as the last line
  if (tty) std::fputs("\x1b[?25h", stdout);
  std::fflush(stdout);
  if (!failure.empty()) throw Error(failure);
  if (limited && rx.state.messages() == 0) {
    std::fprintf(stderr, "bws monitor: no message received on '%s' in %g s\n", url.c_str(), for_s);
    return 3;
  }
  return 0;
}

}  // namespace bws::app
