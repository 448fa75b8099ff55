#include "session/supervisor/shutdown.hpp"

#include "core/error.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <string>

namespace bws::supervisor {
namespace {

// Lock-free atomic: the only thing a signal handler may portably touch
// besides volatile sig_atomic_t.
std::atomic<bool> g_shutdown{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the shutdown flag must be lock-free to be signal-safe");

extern "C" void on_shutdown_signal(int) { g_shutdown.store(true, std::memory_order_relaxed); }

void install(int signal_number, const char* name) {
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = on_shutdown_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // blocking calls elsewhere continue; the loop sees the flag
  if (sigaction(signal_number, &action, nullptr) != 0)
    throw Error(std::string("cannot install the ") + name + " handler: " + std::strerror(errno));
}

}  // namespace

void install_shutdown_handlers() {
  install(SIGINT, "SIGINT");
  install(SIGTERM, "SIGTERM");
}

bool shutdown_requested() { return g_shutdown.load(std::memory_order_relaxed); }

void clear_shutdown_request() { g_shutdown.store(false, std::memory_order_relaxed); }

}  // namespace bws::supervisor
