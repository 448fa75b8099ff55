#pragma once
// SessionGate: who may touch the session's state right now. The session
// thread (the control loop) holds it while it works and lets go only while
// it waits for its next tick; a driver that runs on a thread of its own (the
// protocol script in a real-time run, engine/session/protocol/script_thread.hpp)
// reaches the session only while holding it. So the script's requests land
// between ticks, as they do when the script runs on the session thread, and
// a script busy in a long library call holds nothing the loop needs.
//
// A priority-inheritance mutex: a script thread (low priority) holding the
// gate for one request is lifted to the control thread's priority while the
// control thread waits for it, so a third thread between the two cannot
// delay the tick (priority inversion).
//
// BasicLockable (std::lock_guard, std::unique_lock). Not recursive.

#include <pthread.h>

#include <atomic>
#include <thread>

namespace bws::control {

class SessionGate {
 public:
  SessionGate();
  ~SessionGate();
  SessionGate(const SessionGate&) = delete;
  SessionGate& operator=(const SessionGate&) = delete;

  void lock() noexcept;
  void unlock() noexcept;
  // True on the thread that holds the gate. A batch run steps its script on
  // the session thread itself, which needs no lock to reach its own state.
  bool held_here() const noexcept { return owner_.load(std::memory_order_relaxed) == std::this_thread::get_id(); }

  // The session thread lets go of the gate for a scope (its wait for the
  // next tick, or its wait for a script job) and takes it back at the end.
  class Released {
   public:
    explicit Released(SessionGate& gate) : gate_(gate) { gate_.unlock(); }
    ~Released() { gate_.lock(); }
    Released(const Released&) = delete;
    Released& operator=(const Released&) = delete;

   private:
    SessionGate& gate_;
  };

 private:
  pthread_mutex_t mutex_;
  // Only the holder writes its own id here, so a thread reads its own id
  // back only while it holds the gate; relaxed order is enough.
  std::atomic<std::thread::id> owner_{};
};

}  // namespace bws::control
