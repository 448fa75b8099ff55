#pragma once
// How long the supervisor was watching: session time minus the time its own
// loop was not running (docs/safety.md, "Ages are counted in watched time").
//
// Why: a watchdog asks "has this sensor been silent for longer than its
// limit?". When the control loop itself is late -- the engine descheduled
// for 35 ms -- every sensor looks silent at the next tick although its frames
// sat in the socket buffer, and the load cell, which answers the master's
// SYNC, had no SYNC to answer. Each such stall then raised a false load-cell
// or IMU fault (hold or degrade) on a machine with a noisy scheduler. A
// sensor's age is therefore counted in watched time: a gap between two ticks
// longer than two periods adds (gap - one period) of unwatched time, and an
// age is the session-time age less the unwatched time since the stamp.
// A sensor that was silent before a stall and stays silent after it is still
// caught, once it has been silent for its timeout of watched time. The
// drives' own heartbeat consumers catch a master that stops altogether.
//
// Fixed size, no allocation: control thread.

#include <array>
#include <cstddef>
#include <cstdint>

namespace bws::supervisor {

class WatchedTime {
 public:
  explicit WatchedTime(int64_t period_us) : period_us_(period_us) {}

  // Every tick, in order.
  void tick(int64_t t_us) {
    if (have_last_) {
      const int64_t gap = t_us - last_us_;
      if (gap > 2 * period_us_) {
        unwatched_us_ += gap - period_us_;
        stalls_[static_cast<std::size_t>(n_stalls_ % kStallsHeld)] = Stall{t_us, unwatched_us_};
        ++n_stalls_;
        longest_gap_us_ = gap > longest_gap_us_ ? gap : longest_gap_us_;
      }
    }
    have_last_ = true;
    last_us_ = t_us;
  }

  // Age of something last seen at since_us (<= now), at the latest tick's
  // time now_us, in watched time; never negative.
  int64_t age_us(int64_t now_us, int64_t since_us) const {
    // Unwatched time up to since_us: that of the latest stall resumed by then.
    // Older than every stall held: the oldest held stall's base (a smaller
    // discount, the safe side).
    int64_t unwatched_then = 0;
    long i = n_stalls_ - 1;
    const long oldest = n_stalls_ > kStallsHeld ? n_stalls_ - kStallsHeld : 0;
    for (; i >= oldest; --i) {
      const Stall& s = stalls_[static_cast<std::size_t>(i % kStallsHeld)];
      if (s.resumed_us <= since_us) {
        unwatched_then = s.unwatched_after_us;
        break;
      }
    }
    if (i < oldest && oldest > 0) unwatched_then = stalls_[static_cast<std::size_t>(oldest % kStallsHeld)].unwatched_after_us;
    const int64_t age = (now_us - since_us) - (unwatched_us_ - unwatched_then);
    return age > 0 ? age : 0;
  }

  long stalls() const { return n_stalls_; }
  int64_t unwatched_us() const { return unwatched_us_; }
  int64_t longest_gap_us() const { return longest_gap_us_; }

 private:
  struct Stall {
    int64_t resumed_us;          // the tick after the gap
    int64_t unwatched_after_us;  // cumulative unwatched time including this gap
  };
  static constexpr long kStallsHeld = 32;

  int64_t period_us_;
  bool have_last_ = false;
  int64_t last_us_ = 0;
  int64_t unwatched_us_ = 0;
  int64_t longest_gap_us_ = 0;
  std::array<Stall, kStallsHeld> stalls_{};
  long n_stalls_ = 0;
};

}  // namespace bws::supervisor
