#include "session/protocol/script_thread.hpp"

#include "core/error.hpp"
#include "core/thread_role.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <vector>

namespace bws::session {

using WallClock = std::chrono::steady_clock;

namespace {

// Capped, so that an "unbounded" wait cannot overflow the clock.
WallClock::time_point deadline_after(double limit_s) {
  const double s = std::min(limit_s, 1e7);
  return WallClock::now() + std::chrono::duration_cast<WallClock::duration>(std::chrono::duration<double>(s));
}

}  // namespace

struct ScriptThread::State {
  explicit State(std::function<void(const ScriptJob&)> r, size_t slots) : run(std::move(r)), ring(slots) {}
  std::function<void(const ScriptJob&)> run;
  mutable std::mutex m;
  std::condition_variable work;  // a job was posted, or stop
  std::condition_variable idle;  // a job finished, or the thread ended
  // The jobs not yet done, oldest at `head`; the one in progress stays in its
  // slot until it has run, so the session thread never writes the slot being read.
  std::vector<ScriptJob> ring;
  size_t head = 0, count = 0;
  bool running = false;
  WallClock::time_point running_since{};
  bool stopping = false;
  bool ended = false;
};

ScriptThread::ScriptThread(std::function<void(const ScriptJob&)> run, size_t slots)
    : state_(std::make_shared<State>(std::move(run), slots)) {
  BWS_DEMAND(slots > 0);
  // The thread owns a reference: a detached thread keeps its state alive.
  thread_ = std::thread([st = state_] { loop(st); });
}

ScriptThread::~ScriptThread() {
  if (thread_.joinable()) stop(kStopWaitS);
}

void ScriptThread::loop(const std::shared_ptr<State>& st) {
  yield_to_control(kScriptPriority);
  std::unique_lock<std::mutex> l(st->m);
  for (;;) {
    st->work.wait(l, [&] { return st->stopping || st->count > 0; });
    if (st->stopping) break;
    const ScriptJob& job = st->ring[st->head];
    st->running = true;
    st->running_since = WallClock::now();
    l.unlock();
    st->run(job);
    l.lock();
    st->running = false;
    st->head = (st->head + 1) % st->ring.size();
    --st->count;
    st->idle.notify_all();
  }
  st->ended = true;
  st->idle.notify_all();
}

bool ScriptThread::post(const ScriptJob& job) {
  {
    std::lock_guard<std::mutex> l(state_->m);
    if (state_->stopping || state_->count == state_->ring.size()) return false;
    state_->ring[(state_->head + state_->count) % state_->ring.size()] = job;
    ++state_->count;
  }
  state_->work.notify_one();
  return true;
}

bool ScriptThread::wait_idle(control::SessionGate& gate, double limit_s) {
  const auto deadline = deadline_after(limit_s);
  control::SessionGate::Released let_go(gate);  // the job reaches the session through it
  std::unique_lock<std::mutex> l(state_->m);
  return state_->idle.wait_until(l, deadline, [&] { return state_->count == 0 || state_->ended; });
}

int64_t ScriptThread::busy_since_us() const {
  std::lock_guard<std::mutex> l(state_->m);
  return state_->count > 0 ? state_->ring[state_->head].posted_us : -1;
}

double ScriptThread::running_for_s() const {
  std::lock_guard<std::mutex> l(state_->m);
  if (!state_->running) return 0.0;
  return std::chrono::duration<double>(WallClock::now() - state_->running_since).count();
}

bool ScriptThread::stop(double limit_s) {
  if (!thread_.joinable()) return !abandoned_;
  const auto deadline = deadline_after(limit_s);
  std::unique_lock<std::mutex> l(state_->m);
  state_->stopping = true;
  state_->work.notify_one();
  if (state_->idle.wait_until(l, deadline, [&] { return state_->ended; })) {
    l.unlock();
    thread_.join();
    return true;
  }
  l.unlock();
  // Stuck in a library call that nothing can interrupt: it ends when the
  // call returns, and the state it needs lives as long as it does.
  thread_.detach();
  abandoned_ = true;
  return false;
}

}  // namespace bws::session
