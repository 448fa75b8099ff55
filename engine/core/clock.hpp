#pragma once
// One clock interface, two implementations (DESIGN.md §3): the steady wall
// clock for live and real-time runs, and a simulated clock that is stepped, for
// batch simulation, replay and tests. Engine code takes a Clock& and never asks
// the system for the time itself, so the same code runs in all three modes.

#include <cmath>
#include <cstdint>

namespace bws {

// Seconds to the integer microseconds of message stamps (utime), rounded to nearest.
inline int64_t seconds_to_us(double t_s) { return static_cast<int64_t>(std::llround(t_s * 1e6)); }

class Clock {
 public:
  virtual ~Clock() = default;
  virtual int64_t now_ns() const = 0;
  // Blocks until the clock reaches t_ns (absolute). A simulated clock jumps.
  virtual void sleep_until(int64_t t_ns) = 0;
  // True if the clock runs with the machine's time, so that a duration the
  // kernel measured (a socket frame's age) may be taken off it.
  virtual bool real_time() const { return false; }
};

// CLOCK_MONOTONIC with absolute-deadline sleeps (clock_nanosleep TIMER_ABSTIME),
// so a period scheduled as next += period never drifts.
class SteadyClock final : public Clock {
 public:
  int64_t now_ns() const override;
  void sleep_until(int64_t t_ns) override;
  bool real_time() const override { return true; }
};

class SimClock final : public Clock {
 public:
  explicit SimClock(int64_t start_ns = 0) : t_ns_(start_ns) {}
  int64_t now_ns() const override { return t_ns_; }
  void sleep_until(int64_t t_ns) override {
    if (t_ns > t_ns_) t_ns_ = t_ns;
  }
  void advance(int64_t dt_ns) { t_ns_ += dt_ns; }

 private:
  int64_t t_ns_;
};

// Absolute-deadline periodic schedule: deadlines are start + k * period, never
// "now + period". A tick that starts after its deadline is an overrun; it is
// counted, and the schedule skips ahead to the next future deadline instead of
// bursting to catch up.
class PeriodicSchedule {
 public:
  PeriodicSchedule(Clock& clock, int64_t period_ns);
  // Waits for the next deadline. Returns the lateness of this wake-up [ns].
  int64_t wait_next();
  int64_t period_ns() const { return period_ns_; }
  uint64_t ticks() const { return ticks_; }
  uint64_t overruns() const { return overruns_; }
  // Index of the deadline the last wait_next() waited for on the grid start +
  // k * period (0 before the first): ticks() plus every deadline skipped.
  int64_t deadline_index() const { return (next_ns_ - start_ns_) / period_ns_; }

 private:
  Clock& clock_;
  int64_t period_ns_;
  int64_t start_ns_;
  int64_t next_ns_;
  uint64_t ticks_ = 0;
  uint64_t overruns_ = 0;
};

}  // namespace bws
