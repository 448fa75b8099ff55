#include "session/control/session_gate.hpp"

#include "core/error.hpp"

#include <cstring>
#include <string>

namespace bws::control {
namespace {

void check(int rc, const char* what) {
  if (rc != 0) throw Error(std::string("session gate: ") + what + ": " + std::strerror(rc));
}

}  // namespace

SessionGate::SessionGate() {
  pthread_mutexattr_t attr;
  check(pthread_mutexattr_init(&attr), "mutex attributes");
  // Priority inheritance where the system has it; a plain mutex otherwise
  // (the gate still serialises, only the inversion guard is lost).
  if (pthread_mutexattr_setprotocol(&attr, PTHREAD_PRIO_INHERIT) != 0)
    pthread_mutexattr_setprotocol(&attr, PTHREAD_PRIO_NONE);
  const int rc = pthread_mutex_init(&mutex_, &attr);
  pthread_mutexattr_destroy(&attr);
  check(rc, "mutex");
}

SessionGate::~SessionGate() { pthread_mutex_destroy(&mutex_); }

// Only a programming error fails these (a double lock, an unlock by a
// thread that does not hold it): always-on invariants, not exceptions.
void SessionGate::lock() noexcept {
  BWS_DEMAND(pthread_mutex_lock(&mutex_) == 0);
  owner_.store(std::this_thread::get_id(), std::memory_order_relaxed);
}

void SessionGate::unlock() noexcept {
  owner_.store(std::thread::id(), std::memory_order_relaxed);
  BWS_DEMAND(pthread_mutex_unlock(&mutex_) == 0);
}

}  // namespace bws::control
