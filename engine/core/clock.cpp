#include "core/clock.hpp"

#include "core/error.hpp"

#include <cerrno>
#include <ctime>

namespace bws {

int64_t SteadyClock::now_ns() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void SteadyClock::sleep_until(int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(t_ns % 1000000000LL);
  // Restart after signals: an interrupted sleep must still end at the deadline.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

PeriodicSchedule::PeriodicSchedule(Clock& clock, int64_t period_ns)
    : clock_(clock), period_ns_(period_ns), start_ns_(clock.now_ns()), next_ns_(start_ns_) {
  if (period_ns <= 0) throw Error("schedule period must be positive, got " + std::to_string(period_ns) + " ns");
}

int64_t PeriodicSchedule::wait_next() {
  next_ns_ += period_ns_;
  int64_t now = clock_.now_ns();
  if (now > next_ns_) {
    ++overruns_;
    // Skip missed deadlines, keeping the phase of the original grid.
    const int64_t missed = (now - next_ns_) / period_ns_ + 1;
    next_ns_ += missed * period_ns_;
  }
  clock_.sleep_until(next_ns_);
  ++ticks_;
  now = clock_.now_ns();
  return now - next_ns_;
}

}  // namespace bws
